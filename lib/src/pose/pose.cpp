// Planar pose: IPPE for both minima, Levenberg-Marquardt on SO(3) x R^3
// through the full camera model (see pose.hpp, docs/pose.md).
#include "zynqtag/pose.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include "pose_work.hpp"
#include "zynqtag/error.hpp"

namespace zt {

namespace pose_detail {

void Failure::set(const char* fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
}

Work& thread_work() {
    thread_local Work w;
    return w;
}

}  // namespace pose_detail

namespace {

using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using pose_detail::Failure;
using pose_detail::Mat6;
using pose_detail::Solution;
using pose_detail::Work;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr double kInf = std::numeric_limits<double>::infinity();

Matrix3d to_eigen(const Mat3& m) {
    Matrix3d R;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            R(r, c) = m[static_cast<std::size_t>(3 * r + c)];
    return R;
}

RigidPose to_pose(const Matrix3d& R, const Vector3d& t) {
    RigidPose p;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            p.R[static_cast<std::size_t>(3 * r + c)] = R(r, c);
        p.t[static_cast<std::size_t>(r)] = t(r);
    }
    return p;
}

// Closest rotation (polar decomposition through the SVD).
Matrix3d orthonormalize(const Matrix3d& M) {
    Eigen::JacobiSVD<Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
        Matrix3d U = svd.matrixU();
        U.col(2) *= -1;
        R = U * svd.matrixV().transpose();
    }
    return R;
}

Matrix3d exp_so3(const Vector3d& w) {
    const double th = w.norm();
    if (th < 1e-300)
        return Matrix3d::Identity();
    return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

// Homography from plane points (X, Y) to normalized image points by the DLT
// with Hartley's normalization.
Matrix3d homography(const std::vector<Vector2d>& P, const std::vector<Vector2d>& p) {
    auto norm_T = [](const std::vector<Vector2d>& v) {
        Vector2d c = Vector2d::Zero();
        for (const auto& x : v)
            c += x;
        c /= static_cast<double>(v.size());
        double d = 0;
        for (const auto& x : v)
            d += (x - c).norm();
        d /= static_cast<double>(v.size());
        const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
        Matrix3d T;
        T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
        return T;
    };
    const Matrix3d T1 = norm_T(P), T2 = norm_T(p);
    // The DLT's null vector as the smallest eigenvector of A^T A, accumulated
    // row by row in a fixed 9 x 9 (the points are normalized, so squaring the
    // condition number costs nothing that matters here).
    Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
    for (std::size_t i = 0; i < P.size(); ++i) {
        const Vector3d a = T1 * P[i].homogeneous();
        const Vector3d b = T2 * p[i].homogeneous();
        Eigen::Matrix<double, 9, 1> r1, r2;
        r1 << 0, 0, 0, -a.x(), -a.y(), -1, b.y() * a.x(), b.y() * a.y(), b.y();
        r2 << a.x(), a.y(), 1, 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x();
        AtA.noalias() += r1 * r1.transpose() + r2 * r2.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
    const Eigen::Matrix<double, 9, 1> h = es.eigenvectors().col(0);
    Matrix3d Hn;
    Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
    return T2.inverse() * Hn * T1;
}

// IPPE (Collins and Bartoli 2014, sections 4-5): the two rotations of a plane
// whose homography to normalized image coordinates is H, the plane's origin
// being the reference point.
bool ippe_rotations(const Matrix3d& Hin, Matrix3d& R1, Matrix3d& R2) {
    if (std::abs(Hin(2, 2)) < 1e-300)
        return false;
    const Matrix3d H = Hin / Hin(2, 2);
    const double p = H(0, 2), q = H(1, 2);  // image of the reference point
    Matrix2d J;                             // d(image) / d(plane) at the reference point
    J << H(0, 0) - H(2, 0) * p, H(0, 1) - H(2, 1) * p, H(1, 0) - H(2, 0) * q, H(1, 1) - H(2, 1) * q;
    // Rv rotates the optical axis onto the reference point's ray.
    const Vector3d v = Vector3d(p, q, 1).normalized();
    Matrix3d Rv = Matrix3d::Identity();
    const Vector3d axis = Vector3d::UnitZ().cross(v);
    const double s = axis.norm(), c = v.z();
    if (s > 1e-15)
        Rv = Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
    Eigen::Matrix<double, 2, 3> P;
    P << 1, 0, -p, 0, 1, -q;
    const Matrix2d B = P * Rv.leftCols<2>();
    if (std::abs(B.determinant()) < 1e-300)
        return false;
    const Matrix2d A = B.inverse() * J;
    const Eigen::JacobiSVD<Matrix2d> svd(A);
    const double gamma = svd.singularValues()(0);
    if (!(gamma > 1e-300))
        return false;
    const Matrix2d Rt = A / gamma;
    double b0 = std::sqrt(std::max(0.0, 1 - Rt(0, 0) * Rt(0, 0) - Rt(1, 0) * Rt(1, 0)));
    double b1 = std::sqrt(std::max(0.0, 1 - Rt(0, 1) * Rt(0, 1) - Rt(1, 1) * Rt(1, 1)));
    if (-(Rt(0, 0) * Rt(0, 1) + Rt(1, 0) * Rt(1, 1)) < 0)
        b1 = -b1;
    for (int k = 0; k < 2; ++k) {
        const double sgn = k == 0 ? 1.0 : -1.0;
        const Vector3d c0(Rt(0, 0), Rt(1, 0), sgn * b0);
        const Vector3d c1(Rt(0, 1), Rt(1, 1), sgn * b1);
        Matrix3d Rl;
        Rl.col(0) = c0;
        Rl.col(1) = c1;
        Rl.col(2) = c0.cross(c1);
        (k == 0 ? R1 : R2) = orthonormalize(Rv * Rl);
    }
    return true;
}

// Least-squares translation for a known rotation from normalized rays.
Vector3d translation_for(const Matrix3d& R, const std::vector<Vector3d>& X,
                         const std::vector<Vector2d>& x) {
    Matrix3d A = Matrix3d::Zero();
    Vector3d b = Vector3d::Zero();
    for (std::size_t i = 0; i < X.size(); ++i) {
        const Vector3d RX = R * X[i];
        // t_x - x t_z = x (RX)_z - (RX)_x ; t_y - y t_z = y (RX)_z - (RX)_y
        const Vector3d a1(1, 0, -x[i].x()), a2(0, 1, -x[i].y());
        const double b1 = x[i].x() * RX.z() - RX.x(), b2 = x[i].y() * RX.z() - RX.y();
        A += a1 * a1.transpose() + a2 * a2.transpose();
        b += a1 * b1 + a2 * b2;
    }
    return A.ldlt().solve(b);
}

struct Problem {
    const CameraModel& cam;
    const std::vector<Vector3d>& X;   // object points
    const std::vector<Vector2d>& m;   // observations, pixels, OpenCV convention
    const std::vector<Vector2d>& xn;  // observations, undistorted normalized
};

// Sum of squared residuals (pixels) and, when H and g are given, the
// Gauss-Newton normal equations J^T J and J^T r with respect to (w, t),
// accumulated point by point (no heap). False if a point is not in front of
// the camera.
bool evaluate(const Problem& pb, const Matrix3d& R, const Vector3d& t, double& cost, Mat6* H,
              Vec6* g) {
    cost = 0;
    if (H) {
        H->setZero();
        g->setZero();
    }
    const std::size_t n = pb.X.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vector3d RX = R * pb.X[i];
        const Vector3d Xc = RX + t;
        if (!(Xc.z() > 1e-9))
            return false;
        const double iz = 1.0 / Xc.z();
        const double x = Xc.x() * iz, y = Xc.y() * iz;
        double u, v;
        pb.cam.project(x, y, u, v);
        const Eigen::Vector2d r(u - pb.m[i].x(), v - pb.m[i].y());
        cost += r.squaredNorm();
        if (H) {
            double Jd[4];
            pb.cam.distort_jacobian(x, y, Jd);
            Eigen::Matrix<double, 2, 3> dproj;  // d(x, y) / d Xc
            dproj << iz, 0, -x * iz, 0, iz, -y * iz;
            Eigen::Matrix2d K;
            K << pb.cam.fx * Jd[0], pb.cam.fx * Jd[1], pb.cam.fy * Jd[2], pb.cam.fy * Jd[3];
            const Eigen::Matrix<double, 2, 3> duv = K * dproj;
            Matrix3d skew;  // d Xc / d w = -[RX]x
            skew << 0, RX.z(), -RX.y(), -RX.z(), 0, RX.x(), RX.y(), -RX.x(), 0;
            Eigen::Matrix<double, 2, 6> J;
            J.leftCols<3>() = duv * skew;
            J.rightCols<3>() = duv;
            H->noalias() += J.transpose() * J;
            g->noalias() += J.transpose() * r;
        }
    }
    return true;
}

double rms_of(const Problem& pb, const Matrix3d& R, const Vector3d& t) {
    double cost;
    if (!evaluate(pb, R, t, cost, nullptr, nullptr))
        return kInf;
    return std::sqrt(cost / static_cast<double>(pb.X.size()));
}

Solution refine(const Problem& pb, Matrix3d R, Vector3d t, const PoseOptions& opt) {
    Solution s;
    Mat6 H;
    Vec6 g;
    double cost;
    if (!evaluate(pb, R, t, cost, &H, &g)) {
        s.R = R;
        s.t = t;
        return s;
    }
    double lambda = 1e-3;
    int it = 0;
    for (; opt.refine && it < opt.max_iterations; ++it) {
        bool accepted = false;
        while (lambda < 1e12) {
            Mat6 A = H;
            for (int k = 0; k < 6; ++k)
                A(k, k) += lambda * std::max(H(k, k), 1e-12);
            const Vec6 d = -A.ldlt().solve(g);
            const Matrix3d R2 = exp_so3(d.head<3>()) * R;
            const Vector3d t2 = t + d.tail<3>();
            double cost2;
            if (evaluate(pb, R2, t2, cost2, nullptr, nullptr) && cost2 < cost) {
                const double gain = cost - cost2;
                R = Eigen::Quaterniond(R2).normalized().toRotationMatrix();
                t = t2;
                lambda = std::max(lambda / 10, 1e-12);
                accepted = true;
                const double old = cost;
                evaluate(pb, R, t, cost, &H, &g);
                if (gain <= 1e-12 * old || d.norm() < 1e-12 * (1 + t.norm()))
                    it = opt.max_iterations;  // converged
                break;
            }
            lambda *= 10;
        }
        if (!accepted)
            break;  // no descent left: at the minimum to machine precision
    }
    s.R = R;
    s.t = t;
    s.rms = std::sqrt(cost / static_cast<double>(pb.X.size()));
    s.iters = std::min(it, opt.max_iterations);
    s.JtJ = H;
    return s;
}

// The two IPPE starts for a set of coplanar object points (idx[0 .. count)),
// appended to w.starts.
void planar_starts(const Problem& pb, const int* idx, std::size_t count, Work& w) {
    // A frame on the points' plane: centroid and principal axes.
    Vector3d c = Vector3d::Zero();
    for (std::size_t j = 0; j < count; ++j)
        c += pb.X[static_cast<std::size_t>(idx[j])];
    c /= static_cast<double>(count);
    Matrix3d C = Matrix3d::Zero();
    for (std::size_t j = 0; j < count; ++j) {
        const Vector3d d = pb.X[static_cast<std::size_t>(idx[j])] - c;
        C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Matrix3d> es(C);
    Matrix3d B;  // columns: in-plane e1, e2, normal (ascending eigenvalues)
    B.col(0) = es.eigenvectors().col(2);
    B.col(1) = es.eigenvectors().col(1);
    B.col(2) = B.col(0).cross(B.col(1));
    std::vector<Vector2d>& P = w.P;
    std::vector<Vector2d>& p = w.p;
    std::vector<Vector3d>& Xl = w.Xl;
    P.clear();
    p.clear();
    Xl.clear();
    for (std::size_t j = 0; j < count; ++j) {
        const std::size_t i = static_cast<std::size_t>(idx[j]);
        const Vector3d l = B.transpose() * (pb.X[i] - c);
        P.emplace_back(l.x(), l.y());
        Xl.emplace_back(l.x(), l.y(), 0);
        p.push_back(pb.xn[i]);
    }
    Matrix3d R1, R2;
    if (!ippe_rotations(homography(P, p), R1, R2))
        return;
    for (const Matrix3d* Rl : {&R1, &R2}) {
        const Vector3d tl = translation_for(*Rl, Xl, p);
        // Back to the object frame: Xc = Rl B^T (X - c) + tl.
        const Matrix3d R = *Rl * B.transpose();
        w.starts.emplace_back(R, tl - R * c);
    }
}

double rotation_angle(const Matrix3d& A, const Matrix3d& B) {
    const double c = std::clamp(((A.transpose() * B).trace() - 1) / 2, -1.0, 1.0);
    return std::acos(c);
}

bool finite(const double* v, int n, const char* what, Failure& why) {
    for (int k = 0; k < n; ++k)
        if (!std::isfinite(v[k])) {
            why.set("pose: non-finite %s", what);
            return false;
        }
    return true;
}

// The checks of a tag's corners and size before its pose.
bool check_tag(const std::array<Vec2, 4>& corners, double tag_size, Failure& why) {
    if (!(tag_size > 0) || !std::isfinite(tag_size)) {
        why.set("pose: tag size must be a positive number of metres, got %f", tag_size);
        return false;
    }
    for (const auto& p : corners)
        if (!finite(p.data(), 2, "corner", why))
            return false;
    // The quad must be convex with corners in one turning direction, no three
    // (nearly) collinear, and not tiny.
    double area2 = 0, min_side = kInf;
    int sign = 0;
    for (int i = 0; i < 4; ++i) {
        const auto& a = corners[static_cast<std::size_t>(i)];
        const auto& b = corners[static_cast<std::size_t>((i + 1) % 4)];
        const auto& d = corners[static_cast<std::size_t>((i + 2) % 4)];
        const double e1x = b[0] - a[0], e1y = b[1] - a[1], e2x = d[0] - b[0], e2y = d[1] - b[1];
        const double l1 = std::hypot(e1x, e1y), l2 = std::hypot(e2x, e2y);
        min_side = std::min(min_side, l1);
        const double cr = e1x * e2y - e1y * e2x;
        // sin of the turning angle at b: below sin(2 deg) the corners are collinear.
        if (!(std::abs(cr) > 0.035 * l1 * l2)) {
            why.set("pose: tag corners are collinear or coincide");
            return false;
        }
        const int sg = cr > 0 ? 1 : -1;
        if (sign != 0 && sg != sign) {
            why.set("pose: tag corners do not form a convex quadrilateral");
            return false;
        }
        sign = sg;
        area2 += a[0] * b[1] - a[1] * b[0];
    }
    if (min_side < 2.0 || std::abs(area2) / 2 < 16.0) {
        why.set("pose: tag is too small in the image (side %f px) for a pose", min_side);
        return false;
    }
    return true;
}

}  // namespace

namespace pose_detail {

bool solve(const Vec3* object, const Vec2* image, std::size_t n, const int* group_index,
           const std::size_t* group_end, std::size_t ngroups, const CameraModel& cam,
           const PoseOptions& opt, Work& w, PoseResult& out, Failure& why) {
    if (!check_camera(cam, why))
        return false;
    if (n < 4) {
        why.set("pose: need at least 4 points, got %zu", n);
        return false;
    }
    if (opt.max_iterations < 0 || !(opt.corner_sigma_px >= 0)) {
        why.set("pose: bad options");
        return false;
    }
    w.X.clear();
    w.m.clear();
    w.xn.clear();
    const Problem pb{cam, w.X, w.m, w.xn};
    for (std::size_t i = 0; i < n; ++i) {
        if (!finite(object[i].data(), 3, "object point", why) ||
            !finite(image[i].data(), 2, "image point", why))
            return false;
        const double u = image[i][0] - kApriltagPixelOffset, v = image[i][1] - kApriltagPixelOffset;
        if (cam.width > 0 && cam.height > 0 &&
            (image[i][0] < 0 || image[i][1] < 0 || image[i][0] > cam.width ||
             image[i][1] > cam.height)) {
            why.set("pose: image point (%f, %f) is outside the %dx%d image", image[i][0],
                    image[i][1], cam.width, cam.height);
            return false;
        }
        double x, y;
        if (!cam.unproject(u, v, x, y)) {
            why.set("pose: image point outside the camera model's valid field");
            return false;
        }
        w.X.emplace_back(object[i][0], object[i][1], object[i][2]);
        w.m.emplace_back(u, v);
        w.xn.emplace_back(x, y);
    }

    // Planar or not: the smallest principal spread of the object points.
    std::vector<int>& all = w.all;
    all.resize(n);
    for (std::size_t i = 0; i < all.size(); ++i)
        all[i] = static_cast<int>(i);
    Vector3d c = Vector3d::Zero();
    for (const auto& X : pb.X)
        c += X;
    c /= static_cast<double>(pb.X.size());
    Matrix3d C = Matrix3d::Zero();
    for (const auto& X : pb.X)
        C += (X - c) * (X - c).transpose();
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Matrix3d>(C).eigenvalues();
    if (!(ev(1) > 1e-18 * std::max(1.0, ev(2)))) {
        why.set("pose: object points are collinear or coincide");
        return false;
    }
    const bool planar = ev(0) <= 1e-12 * ev(2);

    auto& starts = w.starts;
    starts.clear();
    if (planar) {
        planar_starts(pb, all.data(), all.size(), w);
    } else {
        if (ngroups == 0) {
            why.set("pose: non-planar object points need planar groups");
            return false;
        }
        for (std::size_t k = 0; k < ngroups; ++k) {
            const std::size_t begin = k ? group_end[k - 1] : 0, size = group_end[k] - begin;
            if (size < 4)
                continue;
            const int* g = group_index + begin;
            for (std::size_t j = 0; j < size; ++j)
                if (g[j] < 0 || static_cast<std::size_t>(g[j]) >= pb.X.size()) {
                    why.set("pose: group index out of range");
                    return false;
                }
            planar_starts(pb, g, size, w);
        }
    }
    if (starts.empty()) {
        why.set("pose: degenerate image points (no homography)");
        return false;
    }

    // Refine the starts (best first), keep distinct minima.
    auto& order = w.order;
    order.clear();
    for (std::size_t i = 0; i < starts.size(); ++i)
        order.emplace_back(rms_of(pb, starts[i].first, starts[i].second), i);
    std::sort(order.begin(), order.end());
    if (order.size() > 6)
        order.resize(6);
    auto& sols = w.sols;
    sols.clear();
    for (const auto& [rms0, i] : order) {
        if (!std::isfinite(rms0))
            continue;  // a start behind the camera
        Solution r = refine(pb, starts[i].first, starts[i].second, opt);
        if (!std::isfinite(r.rms))
            continue;
        bool dup = false;
        for (auto& o : sols) {
            if (rotation_angle(o.R, r.R) < 1e-6 && (o.t - r.t).norm() < 1e-9 * (1 + o.t.norm())) {
                dup = true;
                if (r.rms < o.rms)
                    o = r;
            }
        }
        if (!dup)
            sols.push_back(r);
    }
    if (sols.empty()) {
        why.set("pose: no solution in front of the camera");
        return false;
    }
    std::sort(sols.begin(), sols.end(),
              [](const Solution& a, const Solution& b) { return a.rms < b.rms; });

    out = PoseResult{};
    out.best = {to_pose(sols[0].R, sols[0].t), sols[0].rms, true};
    out.iterations = sols[0].iters;
    if (sols.size() > 1)
        out.alt = {to_pose(sols[1].R, sols[1].t), sols[1].rms, true};
    // Covariance sigma^2 (J^T J)^-1, by eigen-decomposition (pseudo-inverse
    // when a direction is unobservable).
    Eigen::SelfAdjointEigenSolver<Mat6> es(sols[0].JtJ);
    Mat6 inv = Mat6::Zero();
    const double emax = es.eigenvalues().maxCoeff();
    for (int k = 0; k < 6; ++k) {
        const double e = es.eigenvalues()(k);
        if (e > 1e-15 * emax)
            inv += es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose() / e;
    }
    inv *= opt.corner_sigma_px * opt.corner_sigma_px;
    for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 6; ++k)
            out.covariance[static_cast<std::size_t>(6 * r + k)] = inv(r, k);
    return true;
}

}  // namespace pose_detail

RigidPose RigidPose::inverse() const {
    const Matrix3d Rm = to_eigen(R);
    const Vector3d tv(t[0], t[1], t[2]);
    return to_pose(Rm.transpose(), -(Rm.transpose() * tv));
}

double PoseResult::ambiguity_ratio() const {
    if (!alt.valid)
        return kInf;
    return best.error > 0 ? alt.error / best.error : kInf;
}

std::array<Vec3, 4> tag_object_corners(double s) {
    const double h = s / 2;
    return {{{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}}};
}

PoseResult estimate_pose(const std::vector<Vec3>& object, const std::vector<Vec2>& image,
                         const CameraModel& cam, const PoseOptions& opt,
                         const std::vector<std::vector<int>>& groups) {
    Work& w = pose_detail::thread_work();
    Failure& why = w.failure;
    if (!pose_detail::check_camera(cam, why))
        throw InvalidArgument(why.text);
    if (object.size() != image.size())
        throw InvalidArgument("pose: object and image point counts differ");
    w.group_index.clear();
    w.group_end.clear();
    for (const auto& g : groups) {
        w.group_index.insert(w.group_index.end(), g.begin(), g.end());
        w.group_end.push_back(w.group_index.size());
    }
    PoseResult out;
    if (!pose_detail::solve(object.data(), image.data(), object.size(), w.group_index.data(),
                            w.group_end.data(), w.group_end.size(), cam, opt, w, out, why))
        throw InvalidArgument(why.text);
    return out;
}

bool try_estimate_tag_pose(const std::array<Vec2, 4>& corners, double tag_size,
                           const CameraModel& cam, const PoseOptions& opt, PoseResult& out,
                           const char** why) {
    Work& w = pose_detail::thread_work();
    if (why)
        *why = w.failure.text;
    if (!check_tag(corners, tag_size, w.failure))
        return false;
    const auto obj = tag_object_corners(tag_size);
    return pose_detail::solve(obj.data(), corners.data(), 4, nullptr, nullptr, 0, cam, opt, w, out,
                              w.failure);
}

PoseResult estimate_tag_pose(const std::array<Vec2, 4>& corners, double tag_size,
                             const CameraModel& cam, const PoseOptions& opt) {
    PoseResult out;
    const char* why = nullptr;
    if (!try_estimate_tag_pose(corners, tag_size, cam, opt, out, &why))
        throw InvalidArgument(why);
    return out;
}

double reprojection_rms(const RigidPose& pose, const std::vector<Vec3>& object,
                        const std::vector<Vec2>& image, const CameraModel& cam) {
    Work& w = pose_detail::thread_work();
    w.X.clear();
    w.m.clear();
    const Problem pb{cam, w.X, w.m, w.xn};
    for (std::size_t i = 0; i < object.size() && i < image.size(); ++i) {
        w.X.emplace_back(object[i][0], object[i][1], object[i][2]);
        w.m.emplace_back(image[i][0] - kApriltagPixelOffset, image[i][1] - kApriltagPixelOffset);
    }
    return rms_of(pb, to_eigen(pose.R), Vector3d(pose.t[0], pose.t[1], pose.t[2]));
}

// ---- Thesis frames ----------------------------------------------------------

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
Matrix3d rot_x(double a) {
    return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix();
}
Matrix3d rot_y(double a) {
    return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix();
}
Matrix3d rot_z(double a) {
    return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
}
const Matrix3d kS = Eigen::Vector3d(1, -1, 1).asDiagonal();
}  // namespace

CameraInTag camera_in_tag(const RigidPose& tag_in_camera) {
    CameraInTag c;
    c.pose = tag_in_camera.inverse();
    const auto& t = tag_in_camera.t;
    c.thesis_xyz = {t[2], -t[0], -t[1]};
    // Unity's R = Ry(yaw) Rx(pitch) Rz(roll): R(1,2) = -sin(pitch),
    // R(1,0) / R(1,1) = tan(roll), R(0,2) / R(2,2) = tan(yaw).
    const Matrix3d Ru = kS * to_eigen(c.pose.R) * kS;
    const double pitch_u = std::asin(std::clamp(-Ru(1, 2), -1.0, 1.0));
    const double roll_u = std::atan2(Ru(1, 0), Ru(1, 1));
    const double yaw_u = std::atan2(Ru(0, 2), Ru(2, 2));
    c.pitch_deg = pitch_u / kDeg;
    c.roll_deg = -roll_u / kDeg;
    c.yaw_deg = -yaw_u / kDeg;
    return c;
}

RigidPose tag_pose_from_unity(double x, double y, double z, double pitch_deg, double yaw_deg,
                              double roll_deg, double unit_m) {
    const Matrix3d Ru = rot_y(yaw_deg * kDeg) * rot_x(pitch_deg * kDeg) * rot_z(roll_deg * kDeg);
    const Matrix3d Rc = kS * Ru * kS;                       // camera orientation in the tag frame
    const Vector3d cpos = kS * Vector3d(x, y, z) * unit_m;  // camera position in the tag frame
    return to_pose(Rc.transpose(), -(Rc.transpose() * cpos));
}

}  // namespace zt
