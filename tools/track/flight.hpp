// From a tag's (or bundle's) pose in the camera frame to what an autopilot
// takes (docs/board.md, "Frames"):
//
//   camera  apriltag 3's: x right, y down (in the image), z along the optical axis
//   body    MAV_FRAME_BODY_FRD: x forward, y right, z down; X_body = R_bc X_cam + t_bc
//           (the extrinsics: the camera's axes and position in the body frame)
//   tag     x right and y down as printed, z into the tag (pose.hpp); a bundle's
//           frame is the same for the pad as a whole
//   world   NED fixed to the tag / bundle lying flat: north = the printed tag's up
//           (-y), east = its right (+x), down = into the ground (+z)
//
// LANDING_TARGET: angle_x = atan2(x, z), angle_y = atan2(y, z) of the tag centre
// in the camera frame (its angular offset from the optical axis along the
// image's x and y), distance = |t|, size_x / size_y the tag's angular size;
// position (x, y, z) = the tag centre in the body frame, q = the tag frame's
// orientation in the body frame (w, x, y, z).
// VISION_POSITION_ESTIMATE: the body's position and attitude (roll, pitch, yaw
// of R_world<-body, Z-Y-X) in the world frame; covariance = J C J^T with C the
// pose's 6x6 covariance (pose.hpp) and J the numerical Jacobian of the six
// outputs with respect to the pose's (w, t).
#pragma once

#include <array>
#include <string>

#include <zynqtag/pose.hpp>

#include "mavlink.hpp"

namespace zt::track {

struct Extrinsics {
    Mat3 R{0, -1, 0, 1, 0, 0, 0, 0, 1};  // "down": optical axis down, image top forward
    Vec3 t{0, 0, 0};                     // camera position in the body frame, m
};

// "down" (optical axis along body z, image top toward the nose), "forward"
// (optical axis along body x, image top up), or 12 numbers: R_bc row-major
// then t_bc (m). Throws InvalidArgument (R must be a rotation to 1e-4).
Extrinsics parse_extrinsics(const std::string& spec);

// The pose of the target in the camera frame; `size` its size in metres (a
// tag's border, a bundle's largest extent), time in microseconds.
mavlink::LandingTarget landing_target(const RigidPose& target_in_camera, double size,
                                      const Extrinsics& ext, uint64_t time_usec,
                                      uint8_t target_num);

// The vehicle in the target's world frame; covariance from pose.covariance.
mavlink::VisionPositionEstimate vision_position(const PoseResult& pose, const Extrinsics& ext,
                                                uint64_t time_usec, uint8_t reset_counter);

// w x y z of a rotation matrix (row-major), w >= 0.
std::array<double, 4> quaternion(const Mat3& R);

}  // namespace zt::track
