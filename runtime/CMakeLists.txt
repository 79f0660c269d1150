# runtime: the engine. symx_common has no LibTorch in it (config, files).
add_library(symx_common STATIC src/yaml_reader.cc src/atomic_file.cc)
target_include_directories(symx_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_common PUBLIC yaml-cpp)
target_compile_options(symx_common PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_common PROPERTIES POSITION_INDEPENDENT_CODE ON)

# TorchScript model loading (the only runtime file that includes LibTorch)
add_library(symx_model STATIC src/model.cc)
target_include_directories(symx_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_model PRIVATE ${TORCH_LIBRARIES})
target_compile_options(symx_model PRIVATE ${SYMX_WARNINGS})
