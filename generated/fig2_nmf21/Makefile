# The C build of a folder of hons-codegen 0.1.0 output (the same file for every spec).
# Each NAME.mk here (one per spec generated into this folder) adds its targets, so two specs
# generated into one folder never overwrite each other's build rules.
#   make              every controller and every verification simulation
#   make controller   every controller only: NAME_controller.o and libNAME_controller.a
#   make NAME_controller, make NAME_sim, make clean
# DO NOT EDIT: regenerate with `hons-codegen generate`.
CC ?= cc
AR ?= ar
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Wpedantic

all: controller

controller:

clean:

include $(sort $(wildcard *.mk))

.PHONY: all controller clean
