# Sourced by tests/vm/pin.sh and fetch.sh: apt for one Debian suite.
# bookworm is the machine's own apt; any other suite (trixie: a v4l-utils that
# knows the kernels under test) gets a private apt state under build/vm/apt-<suite>/,
# from the same mirror the machine's apt uses, for armhf only, so nothing of the
# machine's own apt configuration changes.
#   zt_apt <suite> apt-get|apt-cache args...
zt_mirror() {
	local m
	m=$(sed -n 's/^URIs: *\(http[^ ]*debian\)\/\{0,1\}$/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -n 1)
	[ -n "$m" ] || m=$(sed -n 's/^deb \(\[[^]]*\] \)\{0,1\}\(http[^ ]*debian\)\/\{0,1\} .*/\2/p' /etc/apt/sources.list 2>/dev/null | head -n 1)
	echo "${m:-http://deb.debian.org/debian}"
}
zt_apt() {
	local suite=$1 tool=$2
	shift 2
	if [ "$suite" = bookworm ]; then
		"$tool" -o APT::Sandbox::User=root "$@"
		return
	fi
	local d=${ZT_VM_DIR:?}/apt-$suite
	local -a o=(-o Dir::Etc::SourceList="$d/sources.list" -o Dir::Etc::SourceParts="$d/parts"
		-o Dir::State::Lists="$d/lists" -o Dir::Cache="$d/cache" -o Dir::State::status=/dev/null
		-o APT::Architecture=armhf -o APT::Architectures=armhf -o APT::Sandbox::User=root)
	if [ ! -s "$d/sources.list" ] || [ -z "$(ls "$d"/lists/*_Packages* 2>/dev/null)" ]; then
		mkdir -p "$d/lists/partial" "$d/cache/archives/partial" "$d/parts"
		echo "deb [arch=armhf signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $(zt_mirror) $suite main" >"$d/sources.list"
		echo "apt: indexes of $suite (armhf) into $d" >&2
		apt-get "${o[@]}" update -q >"$d/update.log" 2>&1 || { cat "$d/update.log" >&2; return 1; }
	fi
	"$tool" "${o[@]}" "$@"
}
