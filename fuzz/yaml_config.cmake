symx_add_fuzzer(yaml_config LIBS symx_runtime)
