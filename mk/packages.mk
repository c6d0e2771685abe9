# Install and packages (docs/packages.md).
#
#   make lib-only     the library alone, without OpenCV or GoogleTest (build/lib-only)
#   make abi-check    its exported interface against lib/abi/ (abidiff)
#   make abi-update   record the current interface as the baseline, on purpose
#   make deb          Debian packages for amd64 and armhf into build/deb/, lintian-checked

LIB_ONLY_BUILD ?= $(BUILD)/lib-only
ZT_ABI_BASELINE := lib/abi/libzynqtag.so.0.abi

.PHONY: lib-only abi-check abi-update deb

lib-only:
	@tests/install/lib_only_build.sh $(CURDIR) $(CURDIR)/$(LIB_ONLY_BUILD) $(JOBS)

# Both on lib-only's tree (incremental): the library as it is packaged, with
# neither the tools nor the tests, and the DWARF abidw reads.
abi-check: lib-only
	@tests/install/abi_check.sh check $(CURDIR) $(CURDIR)/$(LIB_ONLY_BUILD) $(ZT_ABI_BASELINE)

abi-update: lib-only
	@tests/install/abi_check.sh update $(CURDIR) $(CURDIR)/$(LIB_ONLY_BUILD) $(ZT_ABI_BASELINE)

TEST_STEPS += lib-only abi-check

# Not a make test step: its packages come from scripts/setup.sh's deb profile.
# DEB_ARCHS=amd64 builds the host's packages alone.
DEB_ARCHS ?= $(shell dpkg --print-architecture) armhf
deb:
	@scripts/setup.sh deb
	@JOBS=$(JOBS) scripts/deb.sh $(BUILD)/deb $(DEB_ARCHS)
