# Rules of the core: the snapshot benchmark (bytes and time per field
# snapshot in each output format; solver time with fields on and off).
BENCH_TARGETS += bench-output
.PHONY: bench-output
$(BUILD)/bench/bench-snapshots: scripts/bench-snapshots.c $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -o $@ $< $(LIB) $(LDLIBS)
bench-output: $(VFB) $(BUILD)/bench/bench-snapshots ## snapshots: bytes and write time per format, solver time with fields on/off (2 mm and 1 mm figS5, short runs)
	bash scripts/bench-output $(VFB) 0.002 0.2 5 $(BUILD)/bench/output
	bash scripts/bench-output $(VFB) 0.001 0.1 3 $(BUILD)/bench/output
