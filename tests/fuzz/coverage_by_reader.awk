# Sums llvm-cov per-function line counts (demangled, from tests/fuzz/coverage.sh) into one
# row per reader: the reader functions of map_io.cpp, image.cpp, scenario.cpp, problem_io.cpp.
/^File '/ { file = $2; gsub(/[':]/, "", file); sub(/.*\//, "", file); next }
NF < 10 || $1 ~ /^(Name|---|TOTAL)/ { next }
{
  lines = $(NF - 5); missed = $(NF - 4); name = $0
  g = ""
  if (file == "map_io.cpp") {
    if (name ~ /LoadRosMap|Describe|ReadString|Require|ReadNumber|ReadFlag/) g = "map_server YAML (LoadRosMap)"
    else if (name ~ /LoadMovingAiScen/) g = "MovingAI .scen (LoadMovingAiScen)"
    else if (name ~ /LoadMovingAiMap|NextLine|LineField|ParseHeaderInt/) g = "MovingAI .map (LoadMovingAiMap)"
  } else if (file == "image.cpp") {
    if (name ~ /ReadImage|PgmParser/) g = "PGM P2/P5 (ReadImage)"
    else if (name ~ /ReadPng|PngError|PngWarning|Luminance/) g = "PNG (ReadImage via libpng)"
  } else if (file == "scenario.cpp") {
    if (name ~ /ParseScenarios|ParseJsonText|Reader::|ParseRobot|ParseWatchers|ParseStatic|ParseDynamic|ParseScenarioObject|SignedArea|CheckStructure|Show\(|Join|::At\(|RootName|SourceName|MotionModeFromString/) g = "scenario JSON (ParseScenarios)"
  } else if (file == "problem_io.cpp") {
    if (name ~ /ParseRefineProblem|Shorten|Number|Point/) g = "refinement problem JSON (ParseRefineProblem)"
  }
  if (g == "") next
  if (!(g in total)) order[++n] = g
  total[g] += lines; miss[g] += missed
}
END {
  for (i = 1; i <= n; ++i) {
    g = order[i]
    printf "%-46s %5d lines %5d missed %6.1f%%\n", g, total[g], miss[g], 100 * (total[g] - miss[g]) / total[g]
  }
}
