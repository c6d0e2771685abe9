// zynqtag-render: synthetic AprilTag scenes with exact ground truth.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "render.hpp"
#include "zynqtag/error.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

const char* kUsage =
    "usage: zynqtag-render -o IMAGE [options]\n"
    "Renders AprilTags into a camera image (PNG, PGM, ... by extension) and writes\n"
    "the ground truth as JSON (IMAGE with .json, or --json FILE; '-' for stdout).\n"
    "Camera (OpenCV pixel convention: centre of the top-left pixel at (0,0)):\n"
    "  --size WxH             image size (default 640x480)\n"
    "  --camera fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]  intrinsics and distortion\n"
    "  --fov DEG              vertical field of view instead (default 60, centred)\n"
    "Tags (repeatable; apriltag 3's tag frame: x right, y down, z into the tag):\n"
    "  --tag FAMILY,ID,SIZE,TX,TY,TZ[,RX,RY,RZ]\n"
    "                         SIZE in metres across the border (apriltag 3's tagsize),\n"
    "                         T = tag centre in the camera frame (m), R = rotation\n"
    "                         vector of the tag in the camera frame (degrees);\n"
    "                         R = 0 faces the camera upright\n"
    "  --margin CELLS         white paper around each tag (default 0)\n"
    "  --random-tags FAMILY,N,MINPX,MAXPX[,TILT]  N more tags at random, sides MINPX..MAXPX,\n"
    "                         tilted up to TILT degrees (default 45), apart, in the image\n"
    "Picture:\n"
    "  --supersample S        S x S samples per pixel (default 8)\n"
    "  --background GRAY|FILE background level (default 128) or picture\n"
    "  --black L --white L    levels of the tag cells (default 0, 255)\n"
    "  --clutter N            N random gray squares in the background\n"
    "  --occlude X0,Y0,X1,Y1[,GRAY]  rectangle drawn over everything (repeatable)\n"
    "  --occlude-sides N[,GRAY]  N bars across each tag's sides, border only (default 255)\n"
    "  --shadow X0,Y0,X1,Y1[,GAIN]  rectangle whose light is scaled by GAIN (default 0.4)\n"
    "  --gradient GX,GY       illumination gain 1 + GX*(u-W/2)/W + GY*(v-H/2)/H\n"
    "  --vignette V           gain 1 - V*(r/half diagonal)^2 (0..1)\n"
    "  --rolling PX           rolling shutter: tags shift PX pixels right from top to bottom\n"
    "  --motion LEN,DEG       linear motion blur (pixels, direction)\n"
    "  --blur SIGMA           Gaussian blur, defocus (pixels)\n"
    "  --noise SIGMA          additive Gaussian noise, read noise (gray levels)\n"
    "  --shot K               shot noise: variance K * level (gray levels)\n"
    "  --jpeg Q               JPEG compression at quality Q (1..100)\n"
    "  --seed N               seed for noise and clutter (default 1)\n"
    "  --list-families        print the families and exit\n";

std::vector<double> numbers(const std::string& opt, const std::string& s) {
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos <= s.size()) {
        std::size_t end = s.find(',', pos);
        if (end == std::string::npos)
            end = s.size();
        const std::string item = s.substr(pos, end - pos);
        char* stop = nullptr;
        const double x = std::strtod(item.c_str(), &stop);
        if (item.empty() || *stop != '\0' || !std::isfinite(x))
            throw zt::InvalidArgument(opt + " '" + s + "': '" + item + "' is not a number");
        v.push_back(x);
        pos = end + 1;
    }
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        zt::render::Scene scene;
        std::string out, json;
        int W = 640, H = 480;
        double fov = 60;
        std::string camera;
        int clutter = 0;
        double margin = 0;
        std::vector<std::string> tag_specs, random_specs;
        std::vector<double> side_occ;
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto val = [&]() -> std::string {
                if (i + 1 >= argc)
                    throw zt::InvalidArgument(a + " needs a value");
                return argv[++i];
            };
            if (a == "-h" || a == "--help") {
                std::fputs(kUsage, stdout);
                return 0;
            } else if (a == "--list-families") {
                for (const auto& f : zt::render::family_names())
                    std::printf("%s\n", f.c_str());
                return 0;
            } else if (a == "-o" || a == "--output") {
                out = val();
            } else if (a == "--json") {
                json = val();
            } else if (a == "--size") {
                const std::string v = val();
                if (std::sscanf(v.c_str(), "%dx%d", &W, &H) != 2)
                    throw zt::InvalidArgument("--size '" + v + "': expected WxH");
            } else if (a == "--camera") {
                camera = val();
            } else if (a == "--fov") {
                fov = numbers(a, val()).at(0);
            } else if (a == "--tag") {
                tag_specs.push_back(val());
            } else if (a == "--margin") {
                margin = numbers(a, val()).at(0);
            } else if (a == "--supersample") {
                scene.supersample = static_cast<int>(numbers(a, val()).at(0));
            } else if (a == "--background") {
                const std::string v = val();
                char* stop = nullptr;
                const double g = std::strtod(v.c_str(), &stop);
                if (!v.empty() && *stop == '\0')
                    scene.background = g;
                else
                    scene.background_image = v;
            } else if (a == "--black") {
                scene.black = numbers(a, val()).at(0);
            } else if (a == "--white") {
                scene.white = numbers(a, val()).at(0);
            } else if (a == "--clutter") {
                clutter = static_cast<int>(numbers(a, val()).at(0));
            } else if (a == "--occlude") {
                const auto v = numbers(a, val());
                if (v.size() != 4 && v.size() != 5)
                    throw zt::InvalidArgument("--occlude: expected X0,Y0,X1,Y1[,GRAY]");
                zt::render::Polygon p;
                p.points = {{v[0], v[1]}, {v[2], v[1]}, {v[2], v[3]}, {v[0], v[3]}};
                p.gray = v.size() == 5 ? v[4] : 90;
                scene.occluders.push_back(p);
            } else if (a == "--random-tags") {
                random_specs.push_back(val());
            } else if (a == "--occlude-sides") {
                side_occ = numbers(a, val());
                if (side_occ.size() > 2 || side_occ[0] < 0)
                    throw zt::InvalidArgument("--occlude-sides: expected N[,GRAY]");
            } else if (a == "--shadow") {
                const auto v = numbers(a, val());
                if (v.size() != 4 && v.size() != 5)
                    throw zt::InvalidArgument("--shadow: expected X0,Y0,X1,Y1[,GAIN]");
                zt::render::Polygon p;
                p.points = {{v[0], v[1]}, {v[2], v[1]}, {v[2], v[3]}, {v[0], v[3]}};
                p.gray = v.size() == 5 ? v[4] : 0.4;
                scene.shadows.push_back(p);
            } else if (a == "--vignette") {
                scene.vignette = numbers(a, val()).at(0);
            } else if (a == "--rolling") {
                scene.rolling_px = numbers(a, val()).at(0);
            } else if (a == "--shot") {
                scene.shot_noise = numbers(a, val()).at(0);
            } else if (a == "--jpeg") {
                const double q = numbers(a, val()).at(0);
                if (q < 1 || q > 100 || q != std::floor(q))
                    throw zt::InvalidArgument("--jpeg: quality must be an integer 1..100");
                scene.jpeg_quality = static_cast<int>(q);
            } else if (a == "--gradient") {
                const auto v = numbers(a, val());
                if (v.size() != 2)
                    throw zt::InvalidArgument("--gradient: expected GX,GY");
                scene.illum_gx = v[0];
                scene.illum_gy = v[1];
            } else if (a == "--motion") {
                const auto v = numbers(a, val());
                if (v.size() != 2)
                    throw zt::InvalidArgument("--motion: expected LEN,DEG");
                scene.motion_px = v[0];
                scene.motion_deg = v[1];
            } else if (a == "--blur") {
                scene.blur_sigma = numbers(a, val()).at(0);
            } else if (a == "--noise") {
                scene.noise_sigma = numbers(a, val()).at(0);
            } else if (a == "--seed") {
                scene.seed = static_cast<uint32_t>(numbers(a, val()).at(0));
            } else {
                throw zt::InvalidArgument("unknown option '" + a + "' (see --help)");
            }
        }
        if (out.empty())
            throw zt::InvalidArgument("no output image (-o IMAGE); see --help");
        if (W <= 0 || H <= 0)
            throw zt::InvalidArgument("--size: width and height must be positive");
        if (camera.empty()) {
            scene.camera = zt::CameraModel::from_vertical_fov(W, H, fov);
        } else {
            scene.camera = zt::CameraModel::parse(camera);
            scene.camera.width = W;
            scene.camera.height = H;
        }
        for (const std::string& spec : tag_specs) {
            const std::size_t c1 = spec.find(',');
            if (c1 == std::string::npos)
                throw zt::InvalidArgument("--tag '" + spec +
                                          "': expected FAMILY,ID,SIZE,TX,TY,TZ[,RX,RY,RZ]");
            const auto v = numbers("--tag", spec.substr(c1 + 1));
            if (v.size() != 5 && v.size() != 8)
                throw zt::InvalidArgument("--tag '" + spec +
                                          "': expected FAMILY,ID,SIZE,TX,TY,TZ[,RX,RY,RZ]");
            zt::render::TagSpec t;
            t.family = spec.substr(0, c1);
            t.id = static_cast<int>(v[0]);
            if (t.id != v[0])
                throw zt::InvalidArgument("--tag '" + spec + "': the id must be an integer");
            t.size = v[1];
            t.pose.t = {v[2], v[3], v[4]};
            if (v.size() == 8)
                t.pose.R = zt::render::rotation_from_rvec(v[5] * kPi / 180, v[6] * kPi / 180,
                                                          v[7] * kPi / 180);
            t.margin = margin;
            scene.tags.push_back(t);
        }
        for (std::size_t k = 0; k < random_specs.size(); ++k) {
            const std::string& spec = random_specs[k];
            const std::size_t c1 = spec.find(',');
            const auto v = c1 == std::string::npos ? std::vector<double>{}
                                                   : numbers("--random-tags", spec.substr(c1 + 1));
            if (v.size() != 3 && v.size() != 4)
                throw zt::InvalidArgument("--random-tags '" + spec +
                                          "': expected FAMILY,N,MINPX,MAXPX[,TILT]");
            const int n = static_cast<int>(v[0]);
            const int placed = zt::render::add_random_tags(
                scene, spec.substr(0, c1), n, v[1], v[2], v.size() == 4 ? v[3] : 45,
                scene.seed * 31u + static_cast<uint32_t>(k), {}, margin);
            if (placed < n)
                std::fprintf(stderr, "zynqtag-render: placed %d of %d random tags (frame full)\n",
                             placed, n);
        }
        if (!side_occ.empty())
            zt::render::add_side_occluders(scene, static_cast<int>(side_occ[0]),
                                           side_occ.size() == 2 ? side_occ[1] : 255,
                                           scene.seed + 104729u);
        if (clutter > 0)
            zt::render::add_clutter(scene, clutter, scene.seed);
        const zt::render::Rendered r = zt::render::render(scene);
        zt::render::write_image(out, r.image);
        if (json.empty()) {
            const std::size_t dot = out.find_last_of('.');
            json = (dot == std::string::npos ? out : out.substr(0, dot)) + ".json";
        }
        const std::string text = zt::render::truth_json(scene, r, out);
        if (json == "-") {
            std::fputs(text.c_str(), stdout);
        } else {
            std::ofstream f(json);
            f << text;
            if (!f)
                throw zt::IoError(json + ": cannot write ground truth");
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zynqtag-render: %s\n", e.what());
        return 2;
    }
}
