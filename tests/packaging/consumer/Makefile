# A downstream Makefile project using an installed myoface through pkg-config
# (docs/embedding.md). With the install elsewhere than /usr, point pkg-config at it:
#   PKG_CONFIG_PATH=<prefix>/lib/<triple>/pkgconfig make
# O= puts the program elsewhere than this folder.
PKG_CONFIG ?= pkg-config
O ?= .
SRC_DIR := $(dir $(lastword $(MAKEFILE_LIST)))
CXXFLAGS += -std=c++17 -O2 $(shell $(PKG_CONFIG) --cflags myoface myoface-platform)
LDLIBS += $(shell $(PKG_CONFIG) --libs myoface myoface-platform)

$(O)/consumer: $(SRC_DIR)main.cpp
	$(CXX) $(CXXFLAGS) -o $@ $< $(LDFLAGS) $(LDLIBS)
