# the plugin ELF check; elf_check.cc is compiled into the target itself so
# that it carries the fuzzer's coverage instrumentation and sanitizers
symx_add_fuzzer(plugin_elf LIBS symx_plugin_checks)
target_sources(fuzz_plugin_elf PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src/elf_check.cc)
