# What the VM bench counts as a kernel report, sourced by guest/guest.sh
# (busybox sh, on the guest's dmesg) and by run.sh (bash, on the serial
# console of the whole boot): extended regular expressions for grep -E.
#
# ZT_REPORTS: every line that starts or carries a report. KASAN ("BUG:
# KASAN: ...") and other BUGs, every WARN ("WARNING: CPU: ...") and so
# lockdep ("WARNING: possible circular locking dependency detected",
# "WARNING: inconsistent lock state", ...), DMA-API debugging ("DMA-API:
# ..."), oopses, panics, list and refcount corruption, hung tasks,
# sleeping in atomic context.
ZT_REPORTS='BUG:|WARNING:|Oops|Unable to handle|Internal error|kernel BUG|list_add corruption|list_del corruption|refcount_t:|use-after-free|out-of-bounds|blocked for more than|cut here|Kernel panic|possible recursive locking|possible circular locking|inconsistent lock state|suspicious RCU|DMA-API:|ODEBUG:|sleeping function called|scheduling while atomic'
# ZT_REPORTS_INFO: the lines that match ZT_REPORTS and report nothing: what
# DMA-API debugging prints at boot when it is enabled.
ZT_REPORTS_INFO='DMA-API: (preallocated [0-9]+ debug entries|debugging enabled by kernel config)|ODEBUG: (selftest passed|[0-9]+ of [0-9]+ active objects replaced)'
# One class per report line, for the result's detail.
zt_report_class() { # line -> kasan|lockdep|dma-api|odebug|other
	case "$1" in
	*KASAN* | *use-after-free* | *out-of-bounds*) echo kasan ;;
	*"possible recursive locking"* | *"possible circular locking"* | \
		*"inconsistent lock state"* | *"suspicious RCU"* | *"WARNING: possible"* | \
		*MAX_LOCKDEP*) echo lockdep ;;
	*DMA-API:*) echo dma-api ;;
	*ODEBUG:*) echo odebug ;;
	*) echo other ;;
	esac
}
# zt_reports FILE: the report lines of a kernel log, RESULT lines (which
# quote reports) left out.
zt_reports() {
	grep -aE "$ZT_REPORTS" "$1" | grep -avE "$ZT_REPORTS_INFO" | grep -av '^RESULT '
}
# zt_reports_detail FILE: "N report lines (kasan K, lockdep L, dma-api D,
# odebug B, other O): the first 8 | ..." or nothing when there is none.
zt_reports_detail() {
	local tmp n line ka=0 ld=0 dm=0 od=0 ot=0
	tmp=$(mktemp)
	zt_reports "$1" >"$tmp"
	n=$(wc -l <"$tmp")
	if [ "$n" -gt 0 ]; then
		while IFS= read -r line; do
			case "$(zt_report_class "$line")" in
			kasan) ka=$((ka + 1)) ;;
			lockdep) ld=$((ld + 1)) ;;
			dma-api) dm=$((dm + 1)) ;;
			odebug) od=$((od + 1)) ;;
			*) ot=$((ot + 1)) ;;
			esac
		done <"$tmp"
		echo "$n report lines (kasan $ka, lockdep $ld, dma-api $dm, odebug $od, other $ot): $(head -n 8 "$tmp" | cut -c1-200 | sed 's/^\[ *[0-9.]*\] //' | tr '\n' '|' | sed 's/|$//; s/|/ | /g')"
	fi
	rm -f "$tmp"
}
