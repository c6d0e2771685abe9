// zynqtag-render: synthetic AprilTag scenes with exact ground truth.
//
//   zynqtag-render -o scene.png --tag tag36h11,5,0.1,0,0,0.5,10,-20,30 --noise 2
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "cli.hpp"
#include "render.hpp"
#include "zynqtag/error.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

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

namespace {

// "WxH" with both sides positive (the renderer has no frame-size limit of its own).
CLI::Validator image_size() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            int w = 0, h = 0;
            char end = 0;
            if (std::sscanf(s.c_str(), "%dx%d%c", &w, &h, &end) != 2 || w <= 0 || h <= 0)
                return "expected WxH with positive sides (640x480), got '" + s + "'";
            return {};
        },
        "");
}

struct Options {
    std::string out, json, size = "640x480", camera, background = "128";
    std::string occlude_sides, gradient, motion;
    double fov = 60, margin = 0;
    int clutter = 0;
    std::vector<std::string> tags, random_tags, occlude, shadow;
};

// A rectangle X0,Y0,X1,Y1[,V] of --occlude and --shadow; V defaults to `value`.
zt::render::Polygon rectangle(const std::string& opt, const std::string& spec, double value) {
    const auto v = numbers(opt, spec);
    if (v.size() != 4 && v.size() != 5)
        throw zt::InvalidArgument(opt + " '" + spec + "': expected X0,Y0,X1,Y1[,V]");
    zt::render::Polygon p;
    p.points = {{v[0], v[1]}, {v[2], v[1]}, {v[2], v[3]}, {v[0], v[3]}};
    p.gray = v.size() == 5 ? v[4] : value;
    return p;
}

int render(zt::render::Scene& scene, Options& o) {
    int W = 0, H = 0;
    std::sscanf(o.size.c_str(), "%dx%d", &W, &H);
    {
        char* stop = nullptr;
        const double g = std::strtod(o.background.c_str(), &stop);
        if (*stop == '\0')
            scene.background = g;
        else
            scene.background_image = o.background;
    }
    if (o.camera.empty()) {
        scene.camera = zt::CameraModel::from_vertical_fov(W, H, o.fov);
    } else {
        scene.camera = zt::CameraModel::parse(o.camera);
        scene.camera.width = W;
        scene.camera.height = H;
    }
    for (const std::string& spec : o.occlude)
        scene.occluders.push_back(rectangle("--occlude", spec, 90));
    for (const std::string& spec : o.shadow)
        scene.shadows.push_back(rectangle("--shadow", spec, 0.4));
    if (!o.gradient.empty()) {
        const auto v = numbers("--gradient", o.gradient);
        if (v.size() != 2)
            throw zt::InvalidArgument("--gradient '" + o.gradient + "': expected GX,GY");
        scene.illum_gx = v[0];
        scene.illum_gy = v[1];
    }
    if (!o.motion.empty()) {
        const auto v = numbers("--motion", o.motion);
        if (v.size() != 2)
            throw zt::InvalidArgument("--motion '" + o.motion + "': expected LEN,DEG");
        scene.motion_px = v[0];
        scene.motion_deg = v[1];
    }
    std::vector<double> side_occ;
    if (!o.occlude_sides.empty()) {
        side_occ = numbers("--occlude-sides", o.occlude_sides);
        if (side_occ.size() > 2 || side_occ[0] < 0)
            throw zt::InvalidArgument("--occlude-sides '" + o.occlude_sides +
                                      "': expected N[,GRAY]");
    }
    for (const std::string& spec : o.tags) {
        const std::string usage =
            "--tag '" + spec + "': expected FAMILY,ID,SIZE,TX,TY,TZ[,RX,RY,RZ]";
        const std::size_t c1 = spec.find(',');
        if (c1 == std::string::npos)
            throw zt::InvalidArgument(usage);
        const auto v = numbers("--tag", spec.substr(c1 + 1));
        if (v.size() != 5 && v.size() != 8)
            throw zt::InvalidArgument(usage);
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
        t.margin = o.margin;
        scene.tags.push_back(t);
    }
    for (std::size_t k = 0; k < o.random_tags.size(); ++k) {
        const std::string& spec = o.random_tags[k];
        const std::size_t c1 = spec.find(',');
        const auto v = c1 == std::string::npos ? std::vector<double>{}
                                               : numbers("--random-tags", spec.substr(c1 + 1));
        if (v.size() != 3 && v.size() != 4)
            throw zt::InvalidArgument("--random-tags '" + spec +
                                      "': expected FAMILY,N,MINPX,MAXPX[,TILT]");
        const int n = static_cast<int>(v[0]);
        const int placed = zt::render::add_random_tags(
            scene, spec.substr(0, c1), n, v[1], v[2], v.size() == 4 ? v[3] : 45,
            scene.seed * 31u + static_cast<uint32_t>(k), {}, o.margin);
        if (placed < n)
            zt::tools::note("zynqtag-render", "placed " + std::to_string(placed) + " of " +
                                                  std::to_string(n) + " random tags (frame full)");
    }
    if (!side_occ.empty())
        zt::render::add_side_occluders(scene, static_cast<int>(side_occ[0]),
                                       side_occ.size() == 2 ? side_occ[1] : 255,
                                       scene.seed + 104729u);
    if (o.clutter > 0)
        zt::render::add_clutter(scene, o.clutter, scene.seed);
    const zt::render::Rendered r = zt::render::render(scene);
    zt::render::write_image(o.out, r.image);
    std::string json = o.json;
    if (json.empty()) {
        const std::size_t dot = o.out.find_last_of('.');
        json = (dot == std::string::npos ? o.out : o.out.substr(0, dot)) + ".json";
    }
    const std::string text = zt::render::truth_json(scene, r, o.out);
    if (json == "-") {
        std::fputs(text.c_str(), stdout);
    } else {
        std::ofstream f(json);
        f << text;
        if (!f)
            throw zt::IoError(json + ": cannot write ground truth");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    using zt::tools::range;
    zt::render::Scene scene;
    Options o;
    auto app = zt::tools::make_app(
        "zynqtag-render",
        "Renders AprilTags into a camera image (PNG, PGM, ... by extension) and writes the "
        "ground truth as JSON (IMAGE with .json, or --json FILE; - for stdout).");
    app->add_option("-o,--output", o.out, "the image to write")->type_name("IMAGE")->required();
    app->add_option("--json", o.json, "the ground truth's file (- for stdout)")->type_name("FILE");
    const char* cam =
        "Camera (OpenCV's pixel convention: the centre of the top-left pixel is (0,0))";
    app->add_option("--size", o.size, "image size")
        ->type_name("WxH")
        ->check(image_size())
        ->group(cam);
    app->add_option("--camera", o.camera,
                    "intrinsics and distortion fx,fy,cx,cy[,k1,k2,p1,p2[,k3]], or "
                    "equidistant:fx,fy,cx,cy,k1,k2,k3,k4")
        ->type_name("K")
        ->group(cam);
    app->add_option("--fov", o.fov, "vertical field of view instead of --camera, centred")
        ->type_name("DEG")
        ->check(range(1, 179))
        ->group(cam);
    const char* tags = "Tags (apriltag 3's tag frame: x right, y down, z into the tag)";
    app->add_option("--tag", o.tags,
                    "a tag, repeatable: SIZE in metres across the border (apriltag 3's "
                    "tagsize), T the tag centre in the camera frame (m), R the rotation vector "
                    "of the tag in the camera frame (degrees; 0 faces the camera upright)")
        ->type_name("FAMILY,ID,SIZE,TX,TY,TZ[,RX,RY,RZ]")
        ->group(tags);
    app->add_option("--margin", o.margin, "white paper around each tag, in cells")
        ->type_name("CELLS")
        ->check(range(0, 100))
        ->group(tags);
    app->add_option("--random-tags", o.random_tags,
                    "N more tags at random, sides MINPX..MAXPX, tilted up to TILT degrees "
                    "(default 45), apart, in the image; repeatable")
        ->type_name("FAMILY,N,MINPX,MAXPX[,TILT]")
        ->group(tags);
    app->add_flag_callback(
           "--list-families",
           [] {
               for (const auto& f : zt::render::family_names())
                   std::printf("%s\n", f.c_str());
               throw CLI::Success();
           },
           "print the tag families and exit")
        ->group(tags);
    const char* pic = "Picture";
    app->add_option("--supersample", scene.supersample, "S x S samples per pixel")
        ->type_name("S")
        ->check(range(1, 64, true))
        ->group(pic);
    app->add_option("--background", o.background, "background level, or a picture")
        ->type_name("GRAY|FILE")
        ->group(pic);
    app->add_option("--black", scene.black, "level of the black cells")
        ->type_name("L")
        ->check(range(0, 255))
        ->group(pic);
    app->add_option("--white", scene.white, "level of the white cells")
        ->type_name("L")
        ->check(range(0, 255))
        ->group(pic);
    app->add_option("--clutter", o.clutter, "random gray squares in the background")
        ->type_name("N")
        ->check(range(0, 1e6, true))
        ->group(pic);
    app->add_option("--occlude", o.occlude,
                    "a rectangle drawn over everything, GRAY default 90; repeatable")
        ->type_name("X0,Y0,X1,Y1[,GRAY]")
        ->group(pic);
    app->add_option("--occlude-sides", o.occlude_sides,
                    "N bars across each tag's sides, border only, GRAY default 255")
        ->type_name("N[,GRAY]")
        ->group(pic);
    app->add_option("--shadow", o.shadow,
                    "a rectangle whose light is scaled by GAIN, default 0.4; repeatable")
        ->type_name("X0,Y0,X1,Y1[,GAIN]")
        ->group(pic);
    app->add_option("--gradient", o.gradient, "illumination gain 1 + GX*(u-W/2)/W + GY*(v-H/2)/H")
        ->type_name("GX,GY")
        ->group(pic);
    app->add_option("--vignette", scene.vignette, "gain 1 - V*(r/half diagonal)^2")
        ->type_name("V")
        ->check(range(0, 1))
        ->group(pic);
    app->add_option("--rolling", scene.rolling_px,
                    "rolling shutter: tags shift PX pixels right from top to bottom")
        ->type_name("PX")
        ->check(range(-1e4, 1e4))
        ->group(pic);
    app->add_option("--motion", o.motion, "linear motion blur (pixels, direction)")
        ->type_name("LEN,DEG")
        ->group(pic);
    app->add_option("--blur", scene.blur_sigma, "Gaussian blur, defocus (pixels)")
        ->type_name("SIGMA")
        ->check(range(0, 100))
        ->group(pic);
    app->add_option("--noise", scene.noise_sigma,
                    "additive Gaussian noise, read noise (gray levels)")
        ->type_name("SIGMA")
        ->check(range(0, 255))
        ->group(pic);
    app->add_option("--shot", scene.shot_noise, "shot noise: variance K * level (gray levels)")
        ->type_name("K")
        ->check(range(0, 1000))
        ->group(pic);
    app->add_option("--jpeg", scene.jpeg_quality, "JPEG compression at quality Q (0: none)")
        ->type_name("Q")
        ->check(range(0, 100, true))
        ->group(pic);
    app->add_option("--seed", scene.seed, "seed for noise and clutter")
        ->type_name("N")
        ->check(range(0, 4294967295.0, true))
        ->group(pic);
    app->footer(
        "\nExit status: 0 ok, 1 the image or its ground truth could not be written, 2 "
        "usage.\n");
    return zt::tools::run(*app, argc, argv, [&] { return render(scene, o); });
}
