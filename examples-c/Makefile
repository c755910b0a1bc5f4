# Builds the C and C++ examples against an installed ocean-nav, found through pkg-config:
#
#   scripts/install.sh --prefix "$HOME/.local"
#   PKG_CONFIG_PATH="$HOME/.local/lib/pkgconfig" make -C examples-c
#   make -C examples-c run            # runs each example from the project root
#
# Targets: all (every *.c and *.cpp, linked to the shared library), static (every *.c linked to
# libocean_nav.a, as NAME-static), run, clean. BUILD_DIR (default ../build/examples-make) takes the programs.

PKG_CONFIG ?= pkg-config
BUILD_DIR ?= ../build/examples-make
CC ?= cc
CXX ?= c++

C_SOURCES := $(sort $(wildcard *.c))
CXX_SOURCES := $(sort $(wildcard *.cpp))
C_PROGRAMS := $(C_SOURCES:%.c=$(BUILD_DIR)/%)
CXX_PROGRAMS := $(CXX_SOURCES:%.cpp=$(BUILD_DIR)/%)
STATIC_PROGRAMS := $(C_SOURCES:%.c=$(BUILD_DIR)/%-static)

ifeq ($(filter clean,$(MAKECMDGOALS)),)
ifneq ($(shell $(PKG_CONFIG) --exists ocean_nav && echo yes),yes)
$(error pkg-config cannot find ocean_nav: install it with scripts/install.sh --prefix DIR and set PKG_CONFIG_PATH=DIR/lib/pkgconfig)
endif
OCEAN_NAV_CFLAGS := $(shell $(PKG_CONFIG) --cflags ocean_nav)
OCEAN_NAV_LIBS := $(shell $(PKG_CONFIG) --libs ocean_nav)
OCEAN_NAV_LIBDIR := $(shell $(PKG_CONFIG) --variable=libdir ocean_nav)
# Static linking: the archive first, then what it needs (Libs.private), never the shared library.
OCEAN_NAV_STATIC_LIBS := $(OCEAN_NAV_LIBDIR)/libocean_nav.a $(filter-out -L$(OCEAN_NAV_LIBDIR) -locean_nav,$(shell $(PKG_CONFIG) --static --libs ocean_nav))
endif

WARNINGS := -Wall -Wextra -Wpedantic -Werror
CFLAGS ?= -O2
CXXFLAGS ?= -O2
# The installed library is usually outside the loader's search path: record where it is.
RPATH := -Wl,-rpath,$(OCEAN_NAV_LIBDIR)

.PHONY: all static run clean
all: $(C_PROGRAMS) $(CXX_PROGRAMS)
static: $(STATIC_PROGRAMS)

$(BUILD_DIR):
	mkdir -p $@

$(BUILD_DIR)/%: %.c | $(BUILD_DIR)
	$(CC) -std=c99 $(WARNINGS) $(CFLAGS) $(OCEAN_NAV_CFLAGS) $< -o $@ $(LDFLAGS) $(RPATH) $(OCEAN_NAV_LIBS) -lm

$(BUILD_DIR)/%: %.cpp | $(BUILD_DIR)
	$(CXX) -std=c++17 $(WARNINGS) -pthread $(CXXFLAGS) $(OCEAN_NAV_CFLAGS) $< -o $@ $(LDFLAGS) $(RPATH) $(OCEAN_NAV_LIBS)

$(BUILD_DIR)/%-static: %.c | $(BUILD_DIR)
	$(CC) -std=c99 $(WARNINGS) $(CFLAGS) $(OCEAN_NAV_CFLAGS) $< -o $@ $(LDFLAGS) $(OCEAN_NAV_STATIC_LIBS)

run: all
	@set -e; for program in $(abspath $(C_PROGRAMS) $(CXX_PROGRAMS)); do echo "== $$program"; (cd .. && "$$program"); done

clean:
	rm -rf $(BUILD_DIR)
