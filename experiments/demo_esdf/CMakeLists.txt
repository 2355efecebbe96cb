# Small demo: the built-in office map (or a map_server YAML) and its signed ESDF as a PNG.
stwp_add_executable(stwp-demo-esdf SOURCES main.cpp DEPS stwp::sim CLI11::CLI11)
