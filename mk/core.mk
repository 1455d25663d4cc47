# mk/core.mk -- the core's private headers as dependencies (src/*.h, tests/*.h).
$(CORE_OBJ): $(wildcard src/*.h)
$(TEST_BIN): $(wildcard tests/*.h)
$(BENCH_BIN): $(wildcard tests/*.h)
