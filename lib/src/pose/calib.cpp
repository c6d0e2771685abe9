// OpenCV calibration files without OpenCV: the subset of FileStorage's YAML and
// XML that holds a calibration (camera_matrix, distortion_coefficients,
// image_width, image_height), as cv::FileStorage and OpenCV's calibration
// sample write them. The library cross-builds for armhf without OpenCV, so it
// reads them itself; the tests check it against files cv::FileStorage wrote.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "zynqtag/camera.hpp"
#include "zynqtag/error.hpp"

namespace zt {
namespace {

struct Matrix {
    int rows = -1, cols = -1;
    std::vector<double> data;
    bool found = false;
};

std::vector<double> parse_numbers(const std::string& s, const std::string& where) {
    std::vector<double> v;
    const char* p = s.c_str();
    while (*p) {
        while (*p && (std::isspace(static_cast<unsigned char>(*p)) || *p == ','))
            ++p;
        if (!*p)
            break;
        char* end = nullptr;
        const double x = std::strtod(p, &end);
        if (end == p)
            throw InvalidArgument(where + ": '" + std::string(p).substr(0, 20) +
                                  "' is not a number");
        v.push_back(x);
        p = end;
    }
    return v;
}

int parse_int(const std::string& s, const std::string& where) {
    const auto v = parse_numbers(s, where);
    if (v.size() != 1 || v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 1e6)
        throw InvalidArgument(where + ": expected one non-negative integer");
    return static_cast<int>(v[0]);
}

// The first of `names` that is an opencv-matrix (rows, cols, data), in either
// syntax: `node` finds a named node in the text, `field` a field inside it.
template <class Node, class Field>
Matrix find_matrix(const std::string& text, const std::vector<std::string>& names,
                   const std::string& file, Node node, Field field) {
    Matrix m;
    for (const auto& n : names) {
        std::string body;
        if (!node(text, n, body))
            continue;
        const std::string where = file + ": " + n;
        std::string rows, cols, data;
        if (!field(body, "rows", rows) || !field(body, "cols", cols) || !field(body, "data", data))
            throw InvalidArgument(where + ": not an opencv-matrix (rows, cols, data)");
        m.rows = parse_int(rows, where + " rows");
        m.cols = parse_int(cols, where + " cols");
        m.data = parse_numbers(data, where + " data");
        m.found = true;
        return m;
    }
    return m;
}

// ---- XML: <name
// type_id="opencv-matrix"><rows>..</rows><cols>..</cols><dt>d</dt><data>..</data></name>
bool xml_element(const std::string& text, const std::string& tag, std::string& body,
                 std::size_t from = 0, std::size_t to = std::string::npos) {
    std::size_t pos = from;
    while (true) {
        pos = text.find("<" + tag, pos);
        if (pos == std::string::npos || (to != std::string::npos && pos >= to))
            return false;
        const char next = pos + 1 + tag.size() < text.size() ? text[pos + 1 + tag.size()] : '\0';
        if (next == '>' || std::isspace(static_cast<unsigned char>(next)))
            break;
        pos += 1;
    }
    const std::size_t open_end = text.find('>', pos);
    if (open_end == std::string::npos)
        return false;
    const std::size_t close = text.find("</" + tag + ">", open_end);
    if (close == std::string::npos || (to != std::string::npos && close > to))
        throw InvalidArgument("<" + tag + "> is not closed");
    body = text.substr(open_end + 1, close - open_end - 1);
    return true;
}

Matrix xml_matrix(const std::string& text, const std::vector<std::string>& names,
                  const std::string& file) {
    const auto element = [](const std::string& t, const std::string& tag, std::string& body) {
        return xml_element(t, tag, body);
    };
    return find_matrix(text, names, file, element, element);
}

bool xml_scalar(const std::string& text, const std::string& name, int& out,
                const std::string& file) {
    std::string body;
    if (!xml_element(text, name, body))
        return false;
    out = parse_int(body, file + ": " + name);
    return true;
}

// ---- YAML: "name: !!opencv-matrix" then indented rows:, cols:, dt:, data: [ ... ]
// (also ROS's camera_info files, which lack the tag). Flow style
// "name: {rows: 3, cols: 3, data: [...]}" is accepted too.
std::string trim(const std::string& s) {
    std::size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a])))
        ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1])))
        --b;
    return s.substr(a, b - a);
}

// The text of the top-level (unindented) key's value: the rest of its line
// plus the following indented lines. Empty optional when absent.
bool yaml_block(const std::string& text, const std::string& key, std::string& block) {
    std::istringstream in(text);
    std::string line;
    bool inside = false;
    block.clear();
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        const bool indented = !line.empty() && (line[0] == ' ' || line[0] == '\t');
        if (inside) {
            if (indented || trim(line).empty()) {
                block += line + "\n";
                continue;
            }
            return true;
        }
        if (!indented && line.compare(0, key.size() + 1, key + ":") == 0) {
            inside = true;
            block = line.substr(key.size() + 1) + "\n";
        }
    }
    return inside;
}

// "field: value" inside a block, value up to the end of the line, or up to the
// closing ']' when it opens a '['.
bool yaml_field(const std::string& block, const std::string& field, std::string& value) {
    std::size_t pos = 0;
    while ((pos = block.find(field, pos)) != std::string::npos) {
        const bool start_ok =
            pos == 0 ||
            !(std::isalnum(static_cast<unsigned char>(block[pos - 1])) || block[pos - 1] == '_');
        std::size_t p = pos + field.size();
        while (p < block.size() && block[p] == ' ')
            ++p;
        if (start_ok && p < block.size() && block[p] == ':') {
            ++p;
            while (p < block.size() && (block[p] == ' ' || block[p] == '\t'))
                ++p;
            if (p < block.size() && block[p] == '[') {
                const std::size_t close = block.find(']', p);
                if (close == std::string::npos)
                    throw InvalidArgument("'" + field + "': '[' is not closed");
                value = block.substr(p + 1, close - p - 1);
            } else {
                std::size_t e = p;
                while (e < block.size() && block[e] != '\n' && block[e] != ',' && block[e] != '}')
                    ++e;
                value = block.substr(p, e - p);
            }
            return true;
        }
        pos += field.size();
    }
    return false;
}

Matrix yaml_matrix(const std::string& text, const std::vector<std::string>& names,
                   const std::string& file) {
    return find_matrix(text, names, file, yaml_block, yaml_field);
}

bool yaml_scalar(const std::string& text, const std::string& name, int& out,
                 const std::string& file) {
    std::string block;
    if (!yaml_block(text, name, block))
        return false;
    out = parse_int(trim(block), file + ": " + name);
    return true;
}

// A top-level string value, quotes dropped ("" when absent).
std::string yaml_string(const std::string& text, const std::string& name) {
    std::string block;
    if (!yaml_block(text, name, block))
        return "";
    std::string v = trim(block.substr(0, block.find('\n')));
    const std::size_t hash = v.find(" #");
    if (hash != std::string::npos)
        v = trim(v.substr(0, hash));
    if (v.size() >= 2 && (v.front() == '\'' || v.front() == '"') && v.back() == v.front())
        v = v.substr(1, v.size() - 2);
    return v;
}

// A flat list "name: [a, b, ...]" (a ROS CameraInfo message: K, D).
Matrix yaml_list(const std::string& text, const std::string& name, const std::string& file) {
    Matrix m;
    std::string block;
    if (!yaml_block(text, name, block))
        return m;
    const std::string b = trim(block);
    if (b.empty() || b.front() != '[')
        return m;
    const std::size_t close = b.find(']');
    if (close == std::string::npos)
        throw InvalidArgument(file + ": " + name + ": '[' is not closed");
    m.data = parse_numbers(b.substr(1, close - 1), file + ": " + name);
    m.rows = 1;
    m.cols = static_cast<int>(m.data.size());
    m.found = true;
    return m;
}

}  // namespace

CameraModel parse_opencv_calibration(const std::string& text, const std::string& name) {
    const std::string head = trim(text.substr(0, 256));
    const bool xml = head.rfind("<?xml", 0) == 0 || head.rfind("<opencv_storage", 0) == 0;
    std::string probe;
    const bool yaml =
        !xml && (head.rfind("%YAML", 0) == 0 || text.find("camera_matrix:") != std::string::npos ||
                 yaml_block(text, "K", probe));
    if (!xml && !yaml)
        throw InvalidArgument(name +
                              ": not a calibration (OpenCV YAML or XML, or ROS camera_info YAML)");
    const std::vector<std::string> kK = {"camera_matrix", "cameraMatrix", "K"};
    const std::vector<std::string> kD = {"distortion_coefficients", "dist_coeffs", "distCoeffs",
                                         "D"};
    // A ROS CameraInfo message has flat lists: K: [9 values], D: [...].
    Matrix K = xml ? Matrix{} : yaml_list(text, "K", name);
    Matrix D = xml ? Matrix{} : yaml_list(text, "D", name);
    if (K.found && K.data.size() == 9)
        K.rows = K.cols = 3;
    if (!K.found)
        K = xml ? xml_matrix(text, kK, name) : yaml_matrix(text, kK, name);
    if (!D.found)
        D = xml ? xml_matrix(text, kD, name) : yaml_matrix(text, kD, name);
    if (!K.found)
        throw InvalidArgument(name + ": no camera_matrix");
    if (K.rows != 3 || K.cols != 3 || K.data.size() != 9)
        throw InvalidArgument(name + ": camera_matrix must be 3x3 with 9 values");
    const auto& k = K.data;
    if (std::abs(k[3]) > 1e-9 || std::abs(k[6]) > 1e-9 || std::abs(k[7]) > 1e-9 ||
        std::abs(k[8] - 1) > 1e-9)
        throw InvalidArgument(name + ": camera_matrix is not [fx s cx; 0 fy cy; 0 0 1]");
    if (std::abs(k[1]) > 1e-9 * std::abs(k[0]))
        throw InvalidArgument(name + ": camera_matrix has skew, which zynqtag does not model");
    CameraModel cam;
    cam.fx = k[0];
    cam.cx = k[2];
    cam.fy = k[4];
    cam.cy = k[5];

    // The distortion model: ROS's distortion_model (OpenCV's own files have
    // none and are radial-tangential).
    std::string model;
    if (xml) {
        std::string body;
        if (xml_element(text, "distortion_model", body))
            model = trim(body);
    } else {
        model = yaml_string(text, "distortion_model");
    }
    for (char& c : model)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool fisheye = model == "equidistant" || model == "fisheye";
    if (!model.empty() && !fisheye && model != "plumb_bob" && model != "rational_polynomial" &&
        model != "radtan")
        throw InvalidArgument(name + ": distortion_model '" + model +
                              "' is not one zynqtag models (plumb_bob, rational_polynomial, "
                              "equidistant)");
    if (D.found) {
        const std::size_t n = D.data.size();
        if (n > 0 && (static_cast<int>(n) != D.rows * D.cols || (D.rows != 1 && D.cols != 1)))
            throw InvalidArgument(name + ": distortion_coefficients must be a vector");
        if (fisheye) {
            if (n != 4)
                throw InvalidArgument(name +
                                      ": the equidistant model has 4 coefficients (k1..k4), "
                                      "the file gives " +
                                      std::to_string(n));
            cam.dist.model = Distortion::Model::Equidistant;
            cam.dist.k1 = D.data[0];
            cam.dist.k2 = D.data[1];
            cam.dist.k3 = D.data[2];
            cam.dist.k4 = D.data[3];
        } else if (n > 0) {
            if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
                throw InvalidArgument(name + ": distortion_coefficients has " + std::to_string(n) +
                                      " values (OpenCV has 4, 5, 8, 12 or 14)");
            for (std::size_t i = 5; i < n; ++i)
                if (D.data[i] != 0)
                    throw InvalidArgument(
                        name +
                        ": rational, thin-prism or tilt distortion terms are set; "
                        "zynqtag models k1, k2, p1, p2, k3 (or the equidistant k1..k4) only");
            cam.dist.k1 = D.data[0];
            cam.dist.k2 = D.data[1];
            cam.dist.p1 = D.data[2];
            cam.dist.p2 = D.data[3];
            cam.dist.k3 = n >= 5 ? D.data[4] : 0;
        }
    } else if (fisheye) {
        cam.dist.model = Distortion::Model::Equidistant;
    }
    int w = 0, h = 0;
    const auto scalar = [&](const char* key, int& out) {
        return xml ? xml_scalar(text, key, out, name) : yaml_scalar(text, key, out, name);
    };
    const bool hw = scalar("image_width", w) || scalar("width", w);
    const bool hh = scalar("image_height", h) || scalar("height", h);
    if (hw && hh && w > 0 && h > 0) {
        cam.width = w;
        cam.height = h;
    }
    // A ROS CameraInfo's binning and region of interest: the calibration is of
    // the full sensor, the images are the roi, binned.
    int bx = 0, by = 0;
    scalar("binning_x", bx);
    scalar("binning_y", by);
    bx = std::max(bx, 1);
    by = std::max(by, 1);
    int rx = 0, ry = 0, rw = 0, rh = 0;
    std::string roi;
    if (!xml && yaml_block(text, "roi", roi)) {
        std::string v;
        if (yaml_field(roi, "x_offset", v))
            rx = parse_int(trim(v), name + ": roi x_offset");
        if (yaml_field(roi, "y_offset", v))
            ry = parse_int(trim(v), name + ": roi y_offset");
        if (yaml_field(roi, "width", v))
            rw = parse_int(trim(v), name + ": roi width");
        if (yaml_field(roi, "height", v))
            rh = parse_int(trim(v), name + ": roi height");
    }
    if (bx > 1 || by > 1 || rw > 0 || rh > 0) {
        const int full_w = rw > 0 ? rw : cam.width, full_h = rh > 0 ? rh : cam.height;
        cam.cx = (cam.cx - rx) / bx;
        cam.cy = (cam.cy - ry) / by;
        cam.fx /= bx;
        cam.fy /= by;
        cam.width = full_w / bx;
        cam.height = full_h / by;
    }
    try {
        cam.validate();
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(name + ": " + e.what());
    }
    return cam;
}

CameraModel read_opencv_calibration(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw IoError(path + ": cannot open calibration file");
    std::ostringstream ss;
    ss << f.rdbuf();
    if (f.bad())
        throw IoError(path + ": cannot read calibration file");
    return parse_opencv_calibration(ss.str(), path);
}

}  // namespace zt
