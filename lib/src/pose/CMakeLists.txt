# Pose: camera model, calibration files, planar pose (IPPE + LM on SE(3)),
# bundles. Eigen is header-only and arch-independent, so the armhf build uses
# the host's headers; it stays private (the public headers use plain arrays).
find_path(ZT_EIGEN3_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 PATH_SUFFIXES eigen3
          NO_CMAKE_FIND_ROOT_PATH REQUIRED)
target_sources(zynqtag PRIVATE camera.cpp pose.cpp calib.cpp bundle.cpp c_api.cpp)
target_include_directories(zynqtag SYSTEM PRIVATE ${ZT_EIGEN3_INCLUDE_DIR})
