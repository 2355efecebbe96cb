# stwp-scenes: writes a seeded family of generated scenes (maps + arena-rosnav scenarios of
# several kinds: office, field, warehouse, maze, campus) and an index; see docs/scenes.md.
stwp_add_executable(stwp-scenes SOURCES main.cpp DEPS stwp::sim CLI11::CLI11)
