# The A2C trainer's tests (models/); included from tests/CMakeLists.txt.
symx_add_test(a2c_trainer_test SOURCES a2c_trainer_test.cc LIBS symx_train symx_model)
target_compile_definitions(a2c_trainer_test PRIVATE SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
symx_add_test(native_training_test SOURCES native_training_test.cc LIBS symx_train symx_model symx_envs ${TORCH_LIBRARIES})
target_include_directories(native_training_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/models/src)
target_compile_definitions(native_training_test PRIVATE SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(native_training_test symx)
