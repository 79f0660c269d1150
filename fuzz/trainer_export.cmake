symx_add_fuzzer(trainer_export LIBS symx_model)
target_include_directories(fuzz_trainer_export PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
