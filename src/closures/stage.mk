# Figures of the closures stage: Fig. 6G (and the frictional viscosities).
FIGURE_TARGETS += figures-closures
.PHONY: figures-closures
figures-closures: $(VFB)
	@mkdir -p figures
	$(VFB) closures models/closures/fig6g.scene --out figures
