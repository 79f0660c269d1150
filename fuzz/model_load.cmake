symx_add_fuzzer(model_load LIBS symx_model)
