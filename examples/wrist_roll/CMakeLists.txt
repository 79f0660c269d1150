# A symx plugin built outside the symx tree:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<where symx is installed>
#   cmake --build build
cmake_minimum_required(VERSION 3.18)
project(wrist_roll LANGUAGES CXX)

find_package(symx REQUIRED)   # the SDK header, symx::plugin_sdk and symx_add_plugin()

symx_add_plugin(wrist_roll SOURCES wrist_roll.cpp)
