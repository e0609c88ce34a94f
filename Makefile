# vfb — a C toolkit for vibrated gas-fluidized granular beds.
#
# Everything is built out of tree under $(BUILD) (build/ by default):
#   build/libvfb.a      the library (src/*/*.c except the program's main)
#   build/vfb           the command-line program
#   build/tests/        the test programs (tests/test_*.c)
#   build/notebooks/    the literate-C lessons (notebooks-c/*.c), built and run
#
# Variants: `make SAN=1 ...` builds into build-san/ with AddressSanitizer and
# UndefinedBehaviorSanitizer; `make DEBUG=1 ...` builds into build-debug/ with
# -DVFB_DEBUG (floating-point traps, NaN-filled fresh arrays, asserts);
# `make STRICT=1 ...` builds into build-strict/ the release build without LTO
# and -march=native (the same numbers, a portable binary).
#
# Each stage may add rules in src/<stage>/stage.mk (figures, benchmarks,
# paper runs) by appending to FIGURE_TARGETS, BENCH_TARGETS, PAPER_TARGETS.

SHELL      := /bin/bash
CC         ?= gcc
ifeq ($(CC),cc)
CC         := gcc
endif

ifeq ($(SAN),1)
BUILD      ?= build-san
OPTFLAGS   := -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
else ifeq ($(DEBUG),1)
BUILD      ?= build-debug
OPTFLAGS   := -O0 -g -DVFB_DEBUG
else
# -fno-math-errno: sqrt inline without its errno branch (no result changes; 1-2 %
# of a 1 mm tfm2d run); vfb never reads errno after libm.
# -flto with ARCH (-march=native: the build machine's vector units): the
# closures (src/closures) inline into the solvers' cell and face loops. The
# same numbers as without (IEEE arithmetic as written: -std=c11 contracts no
# a * b + c into an FMA), 5-6 % less time per 1 mm tfm2d step; either alone
# gains less than the noise (src/tfm2d/README.md, "Design decisions").
# STRICT=1 builds without them into build-strict/; ARCH= for a portable binary.
# PGO=generate / PGO=use are the two stages of scripts/build-pgo (make pgo).
# The archive of LTO objects needs the compiler's ar: gcc-ar (CC=clang: AR=llvm-ar).
ARCH       ?= -march=native
RELEASE    := -O3 -g -fno-math-errno $(ARCH) -flto=auto
AR         := gcc-ar
ifeq ($(STRICT),1)
BUILD      ?= build-strict
OPTFLAGS   := -O3 -g -fno-math-errno
AR         := ar
else ifeq ($(PGO),generate)
BUILD      ?= build-pgo
OPTFLAGS   := $(RELEASE) -fprofile-generate -fprofile-update=single
else ifeq ($(PGO),use)
BUILD      ?= build-pgo
OPTFLAGS   := $(RELEASE) -fprofile-use -fprofile-partial-training -fprofile-correction
else
BUILD      ?= build
OPTFLAGS   := $(RELEASE)
endif
endif

WARN       := -Wall -Wextra -Wpedantic
# clang reports every `omp simd` loop it leaves scalar (-Wpass-failed): the
# tfm2d row kernels' instances that call the library (Ma-Ahmadi's g0, the
# explicit viscous terms) are scalar by design (src/core/vectorize.h)
ifneq ($(findstring clang,$(shell $(CC) --version 2>/dev/null)),)
WARN       += -Wno-pass-failed
endif
ifeq ($(WERROR),1)
WARN       += -Werror
endif

PKG_CFLAGS := $(shell pkg-config --cflags gsl inih 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs gsl inih 2>/dev/null)
SUNDIALS_LIBS := -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixband \
                 -lsundials_sunlinsolband -lsundials_sunmatrixdense -lsundials_sunlinsoldense
CFLAGS     := -std=c11 -D_GNU_SOURCE $(OPTFLAGS) $(WARN) -fopenmp -Isrc $(PKG_CFLAGS) $(EXTRA_CFLAGS)
LDLIBS     := $(SUNDIALS_LIBS) $(PKG_LIBS) -lpng -lz -lm -fopenmp
TEST_LIBS  := $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)

MAIN_SRC   := src/core/main.c
LIB_SRC    := $(filter-out $(MAIN_SRC),$(sort $(wildcard src/*/*.c)))
LIB_OBJ    := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(LIB_SRC))
TEST_SRC   := $(sort $(wildcard tests/test_*.c))
TEST_BIN   := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
NB_SRC     := $(sort $(wildcard notebooks-c/[0-9][0-9]-*.c))
NB_BIN     := $(patsubst notebooks-c/%.c,$(BUILD)/notebooks/%/run,$(NB_SRC))
LIB        := $(BUILD)/libvfb.a
VFB        := $(BUILD)/vfb

FIGURE_TARGETS :=
BENCH_TARGETS  :=
PAPER_TARGETS  :=

.PHONY: all help deps test test-unit figures notebooks bench paper format lint clean
.DEFAULT_GOAL := all

all: $(VFB) ## build build/vfb and the library

help: ## list the targets
	@echo "vfb make targets:"
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | sort -u | \
	  awk -F':.*## ' '{printf "  %-12s %s\n", $$1, $$2}'
	@echo "variables: SAN=1 (sanitizers, build-san/), DEBUG=1 (FP traps, build-debug/),"
	@echo "  STRICT=1 (no LTO, no -march=native: build-strict/), ARCH= (default -march=native), WERROR=1"

deps: ## install missing Debian packages (scripts/install-deps)
	@bash scripts/install-deps

$(BUILD)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -MMD -MP -c $< -o $@

$(LIB): $(LIB_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

$(VFB): $(BUILD)/obj/core/main.o $(LIB)
	$(CC) $(CFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/tests/%: tests/%.c $(LIB) tests/vfb_test.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -Itests -MMD -MP -o $@ $< $(LIB) $(LDLIBS) $(TEST_LIBS)

# Notebooks find the scenes through VFB_ROOT (the source tree).
$(BUILD)/notebooks/%/run: notebooks-c/%.c $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -DVFB_ROOT='"$(CURDIR)"' -MMD -MP -o $@ $< $(LIB) $(LDLIBS)

test: deps ## build and run the whole test suite (unit tests, CLI tests, notebooks)
	@$(MAKE) --no-print-directory all-tests
	@bash scripts/run-tests $(BUILD)

.PHONY: all-tests
all-tests: $(VFB) $(TEST_BIN) $(NB_BIN)

notebooks: deps $(NB_BIN) ## build, run and render every notebooks-c/NN-name.c to NN-name.md
	@for nb in $(NB_SRC); do bash scripts/notebook $(BUILD) $$nb || exit 1; done

figures: deps ## write every figure into figures/ (grows with each stage)
	@$(MAKE) --no-print-directory $(VFB)
	@$(MAKE) --no-print-directory $(FIGURE_TARGETS)
	@echo "figures written to figures/"

bench: deps ## benchmarks (medians of repeated runs) into build/bench/; includes the full 1 mm tfm2d scene 3 times (about 9 min each; TFM2D_BENCH_FULL=0 skips it)
	@bash scripts/install-deps --bench || echo "bench: LIGGGHTS could not be installed; its comparison is skipped"
	@$(MAKE) --no-print-directory $(VFB)
	@$(MAKE) --no-print-directory $(BENCH_TARGETS)

paper: deps ## full-resolution paper runs (long: hours)
	@$(MAKE) --no-print-directory $(VFB)
	@$(MAKE) --no-print-directory $(PAPER_TARGETS)

# The profile-guided release build (scripts/build-pgo: the release build, a
# minute of training runs of tfm2d, and the build again with their profile).
# The same numbers as build/vfb, 10-11 % less time per 1 mm tfm2d step; the
# tfm2d benchmarks and paper runs use it (src/tfm2d/stage.mk).
PGO_VFB := build-pgo/vfb
ifeq ($(PGO),)
$(PGO_VFB): $(LIB_SRC) $(MAIN_SRC) $(wildcard src/*/*.h) scripts/build-pgo Makefile
	@bash scripts/build-pgo
.PHONY: pgo
pgo: $(PGO_VFB) ## build-pgo/vfb: the release build guided by a profile of tfm2d runs (a minute)
endif

# The fuzz target of the readers (tests/fuzz/fuzz_readers.c: scenes, VTK
# snapshots, tfm2d checkpoints): clang's libFuzzer with ASan and UBSan, the
# library built into build-fuzz/. `make fuzz` runs it FUZZ_SECONDS (an hour)
# on FUZZ_JOBS processes from the seed corpus that tests/fuzz.sh makes; `make
# SAN=1 test` runs a fixed number of inputs (tests/fuzz.sh). Crashes land in
# build-fuzz/ as crash-*; rerun one with build-fuzz/fuzz_readers FILE.
FUZZ_BUILD   := build-fuzz
FUZZ_BIN     := $(FUZZ_BUILD)/fuzz_readers
FUZZ_FLAGS   := -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_SECONDS ?= 3600
FUZZ_JOBS    ?= 2
.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_BIN) ## build the fuzz target of the readers (clang libFuzzer) into build-fuzz/
$(FUZZ_BIN): tests/fuzz/fuzz_readers.c $(LIB_SRC) $(wildcard src/*/*.h)
	@$(MAKE) --no-print-directory CC=clang AR=ar BUILD=$(FUZZ_BUILD) \
	  OPTFLAGS="$(FUZZ_FLAGS) -fsanitize=fuzzer-no-link" $(FUZZ_BUILD)/libvfb.a
	clang -std=c11 -D_GNU_SOURCE $(FUZZ_FLAGS) -fsanitize=fuzzer -fopenmp -Isrc $(PKG_CFLAGS) \
	  -o $@ $< $(FUZZ_BUILD)/libvfb.a $(LDLIBS)

fuzz: deps $(FUZZ_BIN) ## fuzz the scene, VTK and checkpoint readers for FUZZ_SECONDS (3600)
	@bash tests/fuzz.sh --corpus-only
	cd $(FUZZ_BUILD) && ASAN_OPTIONS=detect_leaks=1 ./fuzz_readers -max_total_time=$(FUZZ_SECONDS) \
	  -jobs=$(FUZZ_JOBS) -workers=$(FUZZ_JOBS) -max_len=200000 -print_final_stats=1 corpus

format: ## clang-format every C source in place
	clang-format -i $(wildcard src/*/*.c src/*/*.h tests/*.c tests/*.h tests/fuzz/*.c notebooks-c/*.c)

lint: ## cppcheck and clang-tidy
	cppcheck --quiet --enable=warning,performance,portability --inline-suppr \
	  --suppress=missingIncludeSystem --error-exitcode=1 -Isrc src tests
	@out=$$(clang-tidy --quiet $(LIB_SRC) $(MAIN_SRC) -- -std=c11 -D_GNU_SOURCE -Isrc $(PKG_CFLAGS) 2>&1); \
	  st=$$?; if echo "$$out" | grep -E '^(/|src).*(warning|error):'; then \
	  echo "lint: clang-tidy found the warnings above" >&2; exit 1; fi; exit $$st

clean: ## remove build folders
	rm -rf build build-san build-debug build-*/

-include $(sort $(wildcard src/*/stage.mk))
-include $(LIB_OBJ:.o=.d) $(BUILD)/obj/core/main.d $(TEST_BIN:=.d) $(NB_BIN:=.d)
