# Rules of the dem stage: the benchmark (particle-steps per second), the
# figures (Fig. S3, the dt/stiffness trade-off) and the long paper run.
BENCH_TARGETS += bench-dem
.PHONY: bench-dem
bench-dem: $(VFB) ## dem: particle-steps/s, 50,000 particles, 1 and 2 threads (minutes)
	@mkdir -p $(BUILD)/bench/dem
	bash src/dem/bench.sh $(VFB) $(BUILD)/bench/dem

BENCH_TARGETS += bench-dem-liggghts
.PHONY: bench-dem-liggghts
bench-dem-liggghts: $(VFB) ## dem: vfb beside LIGGGHTS (vfb export liggghts), particle-steps/s per core on 1 and 2 cores
	@mkdir -p $(BUILD)/bench/dem-liggghts
	bash src/dem/liggghts-bench.sh $(VFB) $(BUILD)/bench/dem-liggghts

FIGURE_TARGETS += figures-dem
.PHONY: figures-dem figures-dem-tradeoff figures-dem-figS3
figures-dem: $(VFB) ## dem: figures/figS3.png and figures/dem-tradeoff.png (~15 min on 2 cores)
	bash src/dem/figures.sh $(VFB) $(BUILD) all
figures-dem-figS3: $(VFB)
	bash src/dem/figures.sh $(VFB) $(BUILD) figS3
figures-dem-tradeoff: $(VFB)
	bash src/dem/figures.sh $(VFB) $(BUILD) tradeoff

PAPER_TARGETS += paper-dem
.PHONY: paper-dem
paper-dem: $(VFB) ## dem: the full Table S2 slab (949,458 beads; days)
	$(VFB) run --force models/dem/figS3-paper.scene --out $(BUILD)/paper/dem-figS3
	$(VFB) dem-figure $(BUILD)/paper/dem-figS3
