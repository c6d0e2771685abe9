# zt-vm-accel: the accelerator API against the driver's hardware model in the
# QEMU guest (tests/vm/guest.d/accel.sh runs it). Built for armhf by
# `make armhf` (and on the host, where it compiles but finds no device).
add_executable(zt-vm-accel zt_vm_accel.cpp)
target_link_libraries(zt-vm-accel PRIVATE zynqtag zt_warnings)
