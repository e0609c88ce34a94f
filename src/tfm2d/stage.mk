# Rules of the tfm2d stage (included at the end of the Makefile).
#   make figures : Figs. S5 and S6 at classroom resolution (4 mm, 5 s per run,
#                  six runs, two at a time: a few minutes on 2 cores)
#   make bench   : cell-updates/s on the 1 mm Table S4 grid and the 4 mm
#                  classroom scene for 10 s, 1 and 2 threads (medians of 3
#                  runs), and the full 1 mm scene for 10 s on 2 threads (median
#                  of TFM2D_BENCH_FULL = 3 runs, 9-16 min each; 0 skips them)
#   make paper   : the Table S4 runs at 1 mm for 10 s and their figures (hours)
TFM2D_SCENES := figS5-proposed figS5-schaeffer figS5-srivastava figS6-proposed figS6-schaeffer figS6-srivastava
TFM2D_FIG    := $(BUILD)/tfm2d-figures
# OpenMP environment of the runs: the figures run two scenes at a time on one
# thread each; the paper runs one at a time on both cores, with OpenMP's
# default waiting (spin, then sleep: 1.5x the speed of PASSIVE on 2 threads,
# measured) -- on a machine shared with other work set
# TFM2D_ENV=OMP_WAIT_POLICY=PASSIVE
TFM2D_ENV    ?=
# the program of the benchmarks and the paper runs: the profile-guided build
# (Makefile, make pgo: the same numbers as build/vfb, 10-11 % faster at 1 mm);
# TFM2D_VFB=build/vfb runs them with the plain release build
TFM2D_VFB    ?= $(PGO_VFB)

FIGURE_TARGETS += figures-tfm2d
BENCH_TARGETS  += bench-tfm2d
PAPER_TARGETS  += paper-tfm2d
.PHONY: figures-tfm2d bench-tfm2d paper-tfm2d

figures-tfm2d: $(VFB)
	@mkdir -p figures $(TFM2D_FIG)
	@printf '%s\n' $(TFM2D_SCENES) | xargs -P 2 -I{} env $(TFM2D_ENV) OMP_NUM_THREADS=1 $(VFB) run --force models/tfm2d/{}.scene \
	  --set grid.dx=0.004 --set run.t_end=5 --set output.interval=0.025 --out $(TFM2D_FIG)/{} --quiet
	$(VFB) tfm2d-figure --out figures --name figS5 --t0 4.6 --period 0.2 \
	  $(TFM2D_FIG)/figS5-schaeffer $(TFM2D_FIG)/figS5-srivastava $(TFM2D_FIG)/figS5-proposed
	$(VFB) tfm2d-figure --out figures --name figS6 --t0 4.6 --period 0.2 \
	  $(TFM2D_FIG)/figS6-schaeffer $(TFM2D_FIG)/figS6-srivastava $(TFM2D_FIG)/figS6-proposed

bench-tfm2d: $(TFM2D_VFB)
	@bash src/tfm2d/bench.sh $(TFM2D_VFB) $(BUILD)/bench

paper-tfm2d: $(TFM2D_VFB)
	@mkdir -p figures $(BUILD)/tfm2d-paper
	@printf '%s\n' $(TFM2D_SCENES) | xargs -P 1 -I{} env $(TFM2D_ENV) $(TFM2D_VFB) run --force models/tfm2d/{}.scene \
	  --set output.interval=0.025 --out $(BUILD)/tfm2d-paper/{}
	$(VFB) tfm2d-figure --out figures --name figS5-1mm --t0 9.2 --period 0.2 \
	  $(BUILD)/tfm2d-paper/figS5-schaeffer $(BUILD)/tfm2d-paper/figS5-srivastava $(BUILD)/tfm2d-paper/figS5-proposed
	$(VFB) tfm2d-figure --out figures --name figS6-1mm --t0 9.2 --period 0.2 \
	  $(BUILD)/tfm2d-paper/figS6-schaeffer $(BUILD)/tfm2d-paper/figS6-srivastava $(BUILD)/tfm2d-paper/figS6-proposed

# The 4/2/1 mm trade-off (figS5-proposed, 10 s each; 18.3 min on 2 cores with build-pgo/vfb, 16.3 of them the
# 1 mm run, session 12; 23 min in session 11, 30 and 27.4 min with the release build of session 10):
# figures/tfm2d-tradeoff.{dat,gp,png}. TFM2D_TRADE_T shortens it.
TFM2D_TRADE_T ?= 10
PAPER_TARGETS += tradeoff-tfm2d
.PHONY: tradeoff-tfm2d
tradeoff-tfm2d: $(TFM2D_VFB)
	@mkdir -p figures $(BUILD)/tfm2d-tradeoff
	@for dx in 0.004 0.002 0.001; do $(TFM2D_ENV) $(TFM2D_VFB) run --force models/tfm2d/figS5-proposed.scene --set grid.dx=$$dx \
	  --set run.t_end=$(TFM2D_TRADE_T) --set output.interval=0.05 --out $(BUILD)/tfm2d-tradeoff/dx$$dx --quiet; done
	$(VFB) tfm2d-tradeoff --out figures --from $$(awk "BEGIN{print $(TFM2D_TRADE_T)/3}") --to $(TFM2D_TRADE_T) \
	  $(BUILD)/tfm2d-tradeoff/dx0.004 $(BUILD)/tfm2d-tradeoff/dx0.002 $(BUILD)/tfm2d-tradeoff/dx0.001
