#include "flight.hpp"

#include <cmath>
#include <cstdlib>
#include <vector>

#include <zynqtag/error.hpp>

namespace zt::track {
namespace {

Mat3 mul(const Mat3& a, const Mat3& b) {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0;
            for (int k = 0; k < 3; ++k)
                s +=
                    a[static_cast<std::size_t>(3 * i + k)] * b[static_cast<std::size_t>(3 * k + j)];
            r[static_cast<std::size_t>(3 * i + j)] = s;
        }
    return r;
}

Mat3 transpose(const Mat3& a) {
    return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
}

Vec3 rotate(const Mat3& a, const Vec3& v) {
    return {a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
            a[6] * v[0] + a[7] * v[1] + a[8] * v[2]};
}

// Rodrigues: the rotation of the rotation vector w.
Mat3 exp_so3(const Vec3& w) {
    const double th = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    const Mat3 K{0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0};
    const Mat3 K2 = mul(K, K);
    const double a = th < 1e-12 ? 1.0 : std::sin(th) / th;
    const double b = th < 1e-12 ? 0.5 : (1 - std::cos(th)) / (th * th);
    Mat3 r{1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (std::size_t i = 0; i < 9; ++i)
        r[i] += a * K[i] + b * K2[i];
    return r;
}

// tag / bundle frame -> NED (north = -y, east = +x, down = +z)
const Mat3 kNedFromTarget{0, -1, 0, 1, 0, 0, 0, 0, 1};

// x y z roll pitch yaw of the body in the world
std::array<double, 6> vehicle(const RigidPose& P, const Extrinsics& ext) {
    const Mat3 Rcb = transpose(ext.R);  // body -> camera
    const Vec3 mt = rotate(Rcb, ext.t);
    const Vec3 body_in_cam{-mt[0] - P.t[0], -mt[1] - P.t[1], -mt[2] - P.t[2]};
    const Vec3 in_target = rotate(transpose(P.R), body_in_cam);
    const Vec3 ned = rotate(kNedFromTarget, in_target);
    const Mat3 Rnb = mul(kNedFromTarget, mul(transpose(P.R), Rcb));
    const double pitch = -std::asin(std::max(-1.0, std::min(1.0, Rnb[6])));
    const double roll = std::atan2(Rnb[7], Rnb[8]);
    const double yaw = std::atan2(Rnb[3], Rnb[0]);
    return {ned[0], ned[1], ned[2], roll, pitch, yaw};
}

double wrap(double a) {
    while (a > M_PI)
        a -= 2 * M_PI;
    while (a < -M_PI)
        a += 2 * M_PI;
    return a;
}

}  // namespace

std::array<double, 4> quaternion(const Mat3& R) {
    const double tr = R[0] + R[4] + R[8];
    double w, x, y, z;
    if (tr > 0) {
        const double s = std::sqrt(tr + 1.0) * 2;
        w = 0.25 * s;
        x = (R[7] - R[5]) / s;
        y = (R[2] - R[6]) / s;
        z = (R[3] - R[1]) / s;
    } else if (R[0] > R[4] && R[0] > R[8]) {
        const double s = std::sqrt(1.0 + R[0] - R[4] - R[8]) * 2;
        w = (R[7] - R[5]) / s;
        x = 0.25 * s;
        y = (R[1] + R[3]) / s;
        z = (R[2] + R[6]) / s;
    } else if (R[4] > R[8]) {
        const double s = std::sqrt(1.0 + R[4] - R[0] - R[8]) * 2;
        w = (R[2] - R[6]) / s;
        x = (R[1] + R[3]) / s;
        y = 0.25 * s;
        z = (R[5] + R[7]) / s;
    } else {
        const double s = std::sqrt(1.0 + R[8] - R[0] - R[4]) * 2;
        w = (R[3] - R[1]) / s;
        x = (R[2] + R[6]) / s;
        y = (R[5] + R[7]) / s;
        z = 0.25 * s;
    }
    if (w < 0) {
        w = -w, x = -x, y = -y, z = -z;
    }
    return {w, x, y, z};
}

Extrinsics parse_extrinsics(const std::string& spec) {
    Extrinsics e;
    if (spec == "down" || spec.empty())
        return e;
    if (spec == "forward") {
        e.R = {0, 0, 1, 1, 0, 0, 0, 1, 0};
        return e;
    }
    double v[12];
    int n = 0;
    const char* p = spec.c_str();
    while (*p && n < 12) {
        char* end = nullptr;
        v[n] = std::strtod(p, &end);
        if (end == p || !std::isfinite(v[n]))
            break;
        n++;
        p = end;
        if (*p == ',')
            p++;
        else
            break;
    }
    if (n != 12 || *p != '\0')
        throw InvalidArgument("extrinsics '" + spec +
                              "': expected down, forward or 12 numbers (R row-major, then x,y,z)");
    for (std::size_t i = 0; i < 9; ++i)
        e.R[i] = v[i];
    e.t = {v[9], v[10], v[11]};
    const Mat3 I = mul(e.R, transpose(e.R));
    double err = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            err = std::max(err, std::abs(I[static_cast<std::size_t>(3 * i + j)] - (i == j)));
    const double det = e.R[0] * (e.R[4] * e.R[8] - e.R[5] * e.R[7]) -
                       e.R[1] * (e.R[3] * e.R[8] - e.R[5] * e.R[6]) +
                       e.R[2] * (e.R[3] * e.R[7] - e.R[4] * e.R[6]);
    if (err > 1e-4 || det < 0)
        throw InvalidArgument("extrinsics '" + spec + "': R is not a rotation (R R^T = I, det +1)");
    return e;
}

mavlink::LandingTarget landing_target(const RigidPose& P, double size, const Extrinsics& ext,
                                      uint64_t time_usec, uint8_t target_num) {
    mavlink::LandingTarget m;
    m.time_usec = time_usec;
    m.target_num = target_num;
    m.frame = 12;  // MAV_FRAME_BODY_FRD
    const double d = std::sqrt(P.t[0] * P.t[0] + P.t[1] * P.t[1] + P.t[2] * P.t[2]);
    m.angle_x = static_cast<float>(std::atan2(P.t[0], P.t[2]));
    m.angle_y = static_cast<float>(std::atan2(P.t[1], P.t[2]));
    m.distance = static_cast<float>(d);
    const double ang = d > 0 ? 2 * std::atan(size / (2 * d)) : 0;
    m.size_x = m.size_y = static_cast<float>(ang);
    const Vec3 pb = rotate(ext.R, P.t);
    m.x = static_cast<float>(pb[0] + ext.t[0]);
    m.y = static_cast<float>(pb[1] + ext.t[1]);
    m.z = static_cast<float>(pb[2] + ext.t[2]);
    const auto q = quaternion(mul(ext.R, P.R));
    for (int k = 0; k < 4; ++k)
        m.q[k] = static_cast<float>(q[static_cast<std::size_t>(k)]);
    m.type = 3;  // LANDING_TARGET_TYPE_VISION_FIDUCIAL
    m.position_valid = 1;
    return m;
}

mavlink::VisionPositionEstimate vision_position(const PoseResult& pose, const Extrinsics& ext,
                                                uint64_t time_usec, uint8_t reset_counter) {
    mavlink::VisionPositionEstimate m;
    m.usec = time_usec;
    m.reset_counter = reset_counter;
    const RigidPose& P = pose.best.pose;
    const auto v = vehicle(P, ext);
    m.x = static_cast<float>(v[0]);
    m.y = static_cast<float>(v[1]);
    m.z = static_cast<float>(v[2]);
    m.roll = static_cast<float>(v[3]);
    m.pitch = static_cast<float>(v[4]);
    m.yaw = static_cast<float>(v[5]);
    // J: d(outputs) / d(w, t), central differences; w left-multiplies R (camera frame)
    double J[6][6];
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
        RigidPose a = P, b = P;
        if (k < 3) {
            Vec3 w{0, 0, 0};
            w[static_cast<std::size_t>(k)] = h;
            a.R = mul(exp_so3(w), P.R);
            w[static_cast<std::size_t>(k)] = -h;
            b.R = mul(exp_so3(w), P.R);
        } else {
            a.t[static_cast<std::size_t>(k - 3)] += h;
            b.t[static_cast<std::size_t>(k - 3)] -= h;
        }
        const auto va = vehicle(a, ext), vb = vehicle(b, ext);
        for (int i = 0; i < 6; ++i) {
            double dv = va[static_cast<std::size_t>(i)] - vb[static_cast<std::size_t>(i)];
            if (i >= 3)
                dv = wrap(dv);
            J[i][k] = dv / (2 * h);
        }
    }
    const auto& C = pose.covariance;
    double JC[6][6];
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            double s = 0;
            for (int k = 0; k < 6; ++k)
                s += J[i][k] * C[static_cast<std::size_t>(6 * k + j)];
            JC[i][j] = s;
        }
    int n = 0;
    for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) {
            double s = 0;
            for (int k = 0; k < 6; ++k)
                s += JC[i][k] * J[j][k];
            m.covariance[n++] = static_cast<float>(s);
        }
    return m;
}

}  // namespace zt::track
