# zynqtag-track's tests need node-mavlink (npm), the independent MAVLink
# decoder: installed once into $(BUILD)/npm from the pinned lock file
# (tests/track/npm), then reused (npm's own cache makes a reinstall cheap).
.PHONY: track-npm

TRACK_NPM := $(BUILD)/npm

$(TRACK_NPM)/node_modules/.zt-installed: tests/track/npm/package.json tests/track/npm/package-lock.json
	mkdir -p $(TRACK_NPM)
	cp tests/track/npm/package.json tests/track/npm/package-lock.json $(TRACK_NPM)/
	cd $(TRACK_NPM) && npm ci --no-audit --no-fund --loglevel=error
	touch $@

track-npm: $(TRACK_NPM)/node_modules/.zt-installed

TEST_STEPS += track-npm
