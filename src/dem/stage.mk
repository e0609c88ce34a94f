# Rules of the dem stage: the benchmark (particle-steps per second), the
# figures (Fig. S3, the dt/stiffness trade-off) and the long paper run.
BENCH_TARGETS += bench-dem
.PHONY: bench-dem
bench-dem: $(VFB) ## dem: particle-steps/s, 50,000 particles, 1 and 2 threads (minutes)
	@mkdir -p $(BUILD)/bench/dem
	bash src/dem/bench.sh $(VFB) $(BUILD)/bench/dem
