# An out-of-tree blockflow plugin: only the installed package is used.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<where blockflow is installed>
#   cmake --build build
#   <prefix>/bin/blockflow run wheel.json
cmake_minimum_required(VERSION 3.25)
project(mechanics_plugin LANGUAGES CXX)

find_package(blockflow 0.5 REQUIRED)

# A MODULE library built against blockflow::engine: build/libmechanics.so
blockflow_add_plugin(mechanics SOURCES friction_wheel.cpp)
