#include "detect/decode.hpp"

#include <algorithm>
#include <cmath>

namespace zt {
namespace detail {

namespace {

inline int popcount64(uint64_t v) {
    return __builtin_popcountll(v);
}

// apriltag 3's graymodel: gray = a x + b y + c, least squares.
struct GrayModel {
    double A[3][3] = {};
    double B[3] = {};
    double C[3] = {};
    int n = 0;
    void add(double x, double y, double v) {
        const double r[3] = {x, y, 1};
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++)
                A[i][j] += r[i] * r[j];
            B[i] += r[i] * v;
        }
        n++;
    }
    bool solve() {
        // 3x3 by Cramer's rule
        const double(&a)[3][3] = A;
        const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
        if (!(std::fabs(det) > 1e-12)) {
            // too few samples for a plane: a constant
            C[0] = C[1] = 0;
            C[2] = n > 0 ? B[2] / n : 0;
            return n > 0;
        }
        for (int k = 0; k < 3; k++) {
            double m[3][3];
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    m[i][j] = j == k ? B[i] : a[i][j];
            C[k] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                    m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                    m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
                   det;
        }
        return true;
    }
    double at(double x, double y) const { return C[0] * x + C[1] * y + C[2]; }
};

}  // namespace

int FamilyDecoder::safe_hamming(const TagFamily& f, int max_hamming, double max_false_accept) {
    // chance that a uniformly random word is within h bits of one of the
    // codes in one of the 4 rotations
    double ball = 0, binom = 1;
    int h = 0;
    for (int i = 0; i <= max_hamming; i++) {
        if (i > 0)
            binom = binom * (f.nbits - i + 1) / i;
        ball += binom;
        const double rate =
            4.0 * static_cast<double>(f.codes.size()) * ball / std::ldexp(1.0, f.nbits);
        if (i > 0 && rate > max_false_accept)
            break;
        h = i;
    }
    return h;
}

FamilyDecoder::FamilyDecoder(const TagFamily& f, int max_hamming)
    : f_(&f), max_hamming_(max_hamming) {
    const int W = f.width_at_border, T = f.total_width;
    min_coord_ = (W - T) / 2;
    for (int r = 0; r < 4; r++) {
        cell_[r].resize(f.nbits);
        for (int i = 0; i < f.nbits; i++) {
            int x = f.bit_x[i], y = f.bit_y[i];
            for (int k = 0; k < r; k++) {
                // a quarter turn about the tag centre: tag (u, v) -> (-v, u)
                const int nx = W - 1 - y, ny = x;
                x = nx;
                y = ny;
            }
            cell_[r][i] = (y - min_coord_) * T + (x - min_coord_);
        }
    }
    // h + 1 bit ranges (more if a range would exceed 20 bits)
    const int nb = f.nbits;
    int nch = std::max(max_hamming + 1, (nb + 19) / 20);
    nch = std::min(nch, nb);
    int lo = 0;
    for (int c = 0; c < nch; c++) {
        const int bits = (nb - lo) / (nch - c);
        Chunk ch;
        ch.shift = lo;
        ch.mask = (uint64_t{1} << bits) - 1;
        ch.start.assign((size_t{1} << bits) + 1, 0);
        for (uint64_t code : f.codes)
            ch.start[((code >> lo) & ch.mask) + 1]++;
        for (size_t b = 1; b < ch.start.size(); b++)
            ch.start[b] += ch.start[b - 1];
        ch.ids.resize(f.codes.size());
        std::vector<uint32_t> fill(ch.start.begin(), ch.start.end() - 1);
        for (size_t id = 0; id < f.codes.size(); id++)
            ch.ids[fill[(f.codes[id] >> lo) & ch.mask]++] = static_cast<uint32_t>(id);
        chunks_.push_back(std::move(ch));
        lo += bits;
    }
}

bool FamilyDecoder::lookup(uint64_t word, int& id, int& hamming) const {
    int best = max_hamming_ + 1, best_id = -1;
    for (const Chunk& ch : chunks_) {
        const uint64_t b = (word >> ch.shift) & ch.mask;
        for (uint32_t k = ch.start[b]; k < ch.start[b + 1]; k++) {
            const uint32_t i = ch.ids[k];
            const int d = popcount64(word ^ f_->codes[i]);
            if (d < best || (d == best && static_cast<int>(i) < best_id)) {
                best = d;
                best_id = static_cast<int>(i);
            }
        }
    }
    if (best_id < 0 || best > max_hamming_)
        return false;
    id = best_id;
    hamming = best;
    return true;
}

void FamilyDecoder::decode(const GrayView& im, const Vec2 c[4], double sharpening, DecodeScratch& s,
                           QuadResult& out, int* nearest) const {
    out.valid = false;
    if (nearest)
        *nearest = 1 << 20;
    const TagFamily& f = *f_;
    const int W = f.width_at_border, T = f.total_width;
    // our corners c[0..3] counter-clockwise on the image = tag (-1,-1),
    // (-1,1), (1,1), (1,-1): top-left, bottom-left, bottom-right, top-right
    const Vec2 tag[4] = {{-1, -1}, {-1, 1}, {1, 1}, {1, -1}};
    double H[9];
    if (!homography4(tag, c, H))
        return;

    // border model: just outside (white for normal families) and just inside
    // (black) of the border, one sample per cell along each side
    GrayModel white, black;
    const double pats[8][5] = {
        {-0.5, 0.5, 0, 1, 1}, {0.5, 0.5, 0, 1, 0}, {W + 0.5, 0.5, 0, 1, 1}, {W - 0.5, 0.5, 0, 1, 0},
        {0.5, -0.5, 1, 0, 1}, {0.5, 0.5, 1, 0, 0}, {0.5, W + 0.5, 1, 0, 1}, {0.5, W - 0.5, 1, 0, 0},
    };
    for (const auto& pt : pats) {
        for (int i = 0; i < W; i++) {
            const double tx = 2 * ((pt[0] + i * pt[2]) / W - 0.5);
            const double ty = 2 * ((pt[1] + i * pt[3]) / W - 0.5);
            const Vec2 q = project(H, tx, ty);
            if (!(q.x >= 0 && q.y >= 0 && q.x < im.width && q.y < im.height))
                continue;
            const double v = im.at(static_cast<int>(q.x), static_cast<int>(q.y));
            (pt[4] != 0 ? white : black).add(tx, ty, v);
        }
    }
    if (W > 1) {
        if (!white.solve() || !black.solve())
            return;
    } else {
        if (!white.solve())
            return;
        black.C[0] = black.C[1] = 0;
        black.C[2] = black.n > 0 ? black.B[2] / black.n : 0;
    }
    if ((white.at(0, 0) - black.at(0, 0) < 0) != f.reversed_border)
        return;

    std::fill(s.values.begin(), s.values.end(), 0.0);
    for (int i = 0; i < f.nbits; i++) {
        const double tx = 2 * ((f.bit_x[i] + 0.5) / W - 0.5);
        const double ty = 2 * ((f.bit_y[i] + 0.5) / W - 0.5);
        const Vec2 q = project(H, tx, ty);
        const double v = sample_bilinear(im, q.x, q.y);
        if (v < 0)
            continue;
        const double thresh = (black.at(tx, ty) + white.at(tx, ty)) / 2;
        s.values[static_cast<size_t>(f.bit_y[i] - min_coord_) * T + (f.bit_x[i] - min_coord_)] =
            v - thresh;
    }
    if (sharpening > 0) {
        // apriltag 3's sharpen: a Laplacian over the grid of bit values
        for (int y = 0; y < T; y++) {
            for (int x = 0; x < T; x++) {
                double acc = 4 * s.values[static_cast<size_t>(y) * T + x];
                if (y > 0)
                    acc -= s.values[static_cast<size_t>(y - 1) * T + x];
                if (y + 1 < T)
                    acc -= s.values[static_cast<size_t>(y + 1) * T + x];
                if (x > 0)
                    acc -= s.values[static_cast<size_t>(y) * T + x - 1];
                if (x + 1 < T)
                    acc -= s.values[static_cast<size_t>(y) * T + x + 1];
                s.sharp[static_cast<size_t>(y) * T + x] = acc;
            }
        }
        for (size_t k = 0; k < s.values.size(); k++)
            s.values[k] += sharpening * s.sharp[k];
    }
    double white_score = 0, black_score = 0;
    int white_n = 1, black_n = 1;
    uint64_t word[4] = {0, 0, 0, 0};
    for (int i = 0; i < f.nbits; i++) {
        for (int r = 0; r < 4; r++)
            word[r] = (word[r] << 1) | (s.values[cell_[r][i]] > 0 ? 1u : 0u);
        const double v = s.values[cell_[0][i]];
        if (v > 0) {
            white_score += v;
            white_n++;
        } else {
            black_score -= v;
            black_n++;
        }
    }
    int best_r = -1, best_id = -1, best_h = 1 << 20;
    for (int r = 0; r < 4; r++) {
        int id, h;
        if (lookup(word[r], id, h) && h < best_h) {
            best_r = r;
            best_id = id;
            best_h = h;
        }
    }
    if (nearest) {
        if (best_r >= 0) {
            *nearest = best_h;
        } else {
            for (int r = 0; r < 4; r++)
                for (uint64_t code : f.codes)
                    *nearest = std::min(*nearest, popcount64(word[r] ^ code));
        }
    }
    if (best_r < 0)
        return;
    // the true tag frame: our frame point = R^r(true point), R(u, v) = (-v, u)
    double M[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int k = 0; k < best_r; k++) {
        const double R[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
        double P[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                P[3 * i + j] = R[3 * i] * M[j] + R[3 * i + 1] * M[3 + j] + R[3 * i + 2] * M[6 + j];
        std::copy(P, P + 9, M);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out.H[3 * i + j] = H[3 * i] * M[j] + H[3 * i + 1] * M[3 + j] + H[3 * i + 2] * M[6 + j];
    // apriltag 3's corner order: tag (-1,1), (1,1), (1,-1), (-1,-1)
    const Vec2 corner_tag[4] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
    for (int k = 0; k < 4; k++)
        out.corners[k] = project(out.H, corner_tag[k].x, corner_tag[k].y);
    out.center = project(out.H, 0, 0);
    out.id = best_id;
    out.hamming = best_h;
    out.margin = std::min(white_score / white_n, black_score / black_n);
    out.valid = true;
}

}  // namespace detail
}  // namespace zt
