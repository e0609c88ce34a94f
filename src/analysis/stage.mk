# Figures of the analysis stage: one frame of a synthetic triangular-lattice
# bed with the detected bubbles outlined and numbered (a second or so).
FIGURE_TARGETS += figures-analysis
.PHONY: figures-analysis
figures-analysis: $(VFB)
	@mkdir -p figures $(BUILD)/analysis-figure
	$(VFB) analyze --make-synthetic $(BUILD)/analysis-figure/lattice --count 40
	$(VFB) analyze $(BUILD)/analysis-figure/lattice --out $(BUILD)/analysis-figure/out --segment 20 --figure-frame 7
	cp $(BUILD)/analysis-figure/out/bubbles_frame.png $(BUILD)/analysis-figure/out/bubbles_frame.gp \
	   $(BUILD)/analysis-figure/out/bubbles_frame.dat $(BUILD)/analysis-figure/out/bubbles_outline.dat \
	   $(BUILD)/analysis-figure/out/bubbles_labels.dat $(BUILD)/analysis-figure/out/bubbles_surface.dat \
	   $(BUILD)/analysis-figure/out/bubbles.md figures/
