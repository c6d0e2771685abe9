// Register-map agreement check: the HLS top's s_axilite offset pragmas
// (hls/zt_core.cpp) against the register map the driver uses
// (include/zynqtag/regs.h). It fails if they disagree in any way:
//
//  - every argument of the top function has exactly one s_axilite pragma, in
//    bundle "control", with an explicit offset= (the default layout would
//    follow argument order and silently move registers);
//  - each offset equals the regs.h register of that argument, by one naming
//    rule: scalar `s` <-> ZT_REG_<S>, output scalar (a pointer on s_axilite
//    only) `o` <-> ZT_REG_<O> with its ap_vld control register
//    ZT_REG_<O>_CTRL 4 bytes above, where Vitis HLS puts it;
//  - every memory (m_axi) argument `p` has offset=off and no register: its
//    plane's address is the scalar argument `p_addr` (so ZT_REG_P_ADDR), which
//    the core itself can check;
//  - every argument register regs.h defines (a hex offset in 0x10..ZT_REG_SPAN)
//    is claimed by exactly one argument; offsets are 8-byte aligned and unique;
//  - ZT_REG_SPAN is the end of the last argument's 8-byte slot, no more, no less;
//  - the block protocol is ap_ctrl_hs on the same bundle, and regs.h's
//    handshake registers sit where Vitis HLS puts them (0x00/0x04/0x08/0x0c);
//  - run_hls.tcl sets 32-bit m_axi addresses, as the 32-bit address arguments assume.
//
// Usage: zt_hls_regmap_check --hls FILE --regs FILE --tcl FILE [--self-test]
// --self-test applies a series of deliberate alterations to copies of the same
// texts and requires the check to reject every one (and to accept the original).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <zynqtag/regs.h>

namespace {

std::string read_file(const std::string& path) {
    std::ifstream f(path);
    if (!f)
        throw std::runtime_error("cannot read " + path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string upper(std::string s) {
    for (auto& c : s)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

// Backslash-newline continuations joined, as the preprocessor does.
std::string join_continuations(const std::string& s) {
    return std::regex_replace(s, std::regex("\\\\\\r?\\n"), " ");
}

std::string strip_comments(const std::string& s) {
    std::string out = std::regex_replace(s, std::regex("/\\*[\\s\\S]*?\\*/"), " ");
    return std::regex_replace(out, std::regex("//[^\\n]*"), "");
}

struct Pragma {
    std::string mode;
    std::map<std::string, std::string> kv;
    std::string text;
};

// All `#pragma HLS INTERFACE` lines, in either spelling (mode=m_axi or a bare
// mode word; `key=value` with or without spaces around '=').
std::vector<Pragma> interface_pragmas(const std::string& src) {
    std::vector<Pragma> out;
    std::istringstream in(join_continuations(src));
    std::string line;
    const std::regex head("^\\s*#\\s*pragma\\s+HLS\\s+INTERFACE\\b(.*)$", std::regex::icase);
    const std::regex kv("([A-Za-z_][A-Za-z0-9_]*)\\s*=\\s*([^\\s]+)|([A-Za-z_][A-Za-z0-9_]*)");
    while (std::getline(in, line)) {
        std::smatch m;
        if (!std::regex_match(line, m, head))
            continue;
        Pragma p;
        p.text = line;
        const std::string rest = m[1];
        for (auto it = std::sregex_iterator(rest.begin(), rest.end(), kv);
             it != std::sregex_iterator(); ++it) {
            if ((*it)[1].matched)
                p.kv[(*it)[1]] = (*it)[2];
            else if (p.mode.empty())
                p.mode = (*it)[3];
        }
        if (p.kv.count("mode"))
            p.mode = p.kv["mode"];
        out.push_back(p);
    }
    return out;
}

struct Param {
    std::string name;
    bool pointer;
};

// Parameters of `void zt_core(...)` (the definition).
std::vector<Param> top_parameters(const std::string& src, std::vector<std::string>& errs) {
    const std::string s = strip_comments(src);
    const std::regex def("\\bvoid\\s+zt_core\\s*\\(([^)]*)\\)\\s*\\{");
    std::smatch m;
    if (!std::regex_search(s, m, def)) {
        errs.push_back("the definition of the top function void zt_core(...) was not found");
        return {};
    }
    std::vector<Param> names;
    std::stringstream list(m[1].str());
    std::string param;
    const std::regex last_ident("([A-Za-z_][A-Za-z0-9_]*)\\s*(\\[[^\\]]*\\])?\\s*$");
    while (std::getline(list, param, ',')) {
        std::smatch pm;
        if (std::regex_search(param, pm, last_ident))
            names.push_back({pm[1], param.find('*') != std::string::npos});
        else
            errs.push_back("cannot read the top function's parameter '" + param + "'");
    }
    return names;
}

struct Reg {
    std::string name;
    unsigned long value;
};

// `#define ZT_REG_<NAME> 0x..` lines; the argument registers are those in
// 0x10..ZT_REG_SPAN (field masks and bit values are not hex offsets there).
std::vector<Reg> regs_defines(const std::string& regs) {
    std::vector<Reg> out;
    const std::regex def("#\\s*define\\s+(ZT_REG_[A-Z0-9_]+)\\s+(0[xX][0-9a-fA-F]+)[uU]?\\b");
    const std::string s = strip_comments(regs);
    for (auto it = std::sregex_iterator(s.begin(), s.end(), def); it != std::sregex_iterator();
         ++it)
        out.push_back({(*it)[1], std::stoul((*it)[2], nullptr, 16)});
    return out;
}

std::string hex(unsigned long v) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%02lx", v);
    return b;
}

std::vector<std::string> check(const std::string& hls, const std::string& regs,
                               const std::string& tcl) {
    std::vector<std::string> errs;
    const std::vector<Reg> defs = regs_defines(regs);
    std::map<std::string, unsigned long> by_name;
    for (const auto& r : defs)
        by_name[r.name] = r.value;
    if (!by_name.count("ZT_REG_SPAN")) {
        errs.push_back("regs.h: ZT_REG_SPAN not found");
        return errs;
    }
    const unsigned long span = by_name["ZT_REG_SPAN"];

    // Vitis HLS's ap_ctrl_hs block.
    const std::pair<const char*, unsigned long> fixed[] = {
        {"ZT_REG_CTRL", 0x00}, {"ZT_REG_GIE", 0x04}, {"ZT_REG_IER", 0x08}, {"ZT_REG_ISR", 0x0c}};
    for (const auto& f : fixed) {
        if (!by_name.count(f.first) || by_name[f.first] != f.second)
            errs.push_back(std::string("regs.h: ") + f.first + " must be " + hex(f.second) +
                           " (Vitis HLS's ap_ctrl_hs block)");
    }

    std::map<std::string, unsigned long> arg_regs;  // name -> offset, 0x10..span
    for (const auto& r : defs) {
        if (r.name != "ZT_REG_SPAN" && r.value >= 0x10 && r.value < span)
            arg_regs[r.name] = r.value;
    }

    const std::vector<Pragma> pragmas = interface_pragmas(hls);
    const std::vector<Param> params = top_parameters(hls, errs);
    std::map<std::string, std::vector<const Pragma*>> axil, maxi;
    bool ctrl_hs = false, ret_axil = false;
    for (const auto& p : pragmas) {
        const auto port = p.kv.count("port") ? p.kv.at("port") : std::string();
        if (p.mode == "s_axilite") {
            if (port == "return") {
                ret_axil = true;
                if (!p.kv.count("bundle") || p.kv.at("bundle") != "control")
                    errs.push_back("the return port's s_axilite pragma is not in bundle control");
            } else {
                axil[port].push_back(&p);
            }
        } else if (p.mode == "m_axi") {
            maxi[port].push_back(&p);
        } else if (p.mode == "ap_ctrl_hs" && port == "return") {
            ctrl_hs = true;
        }
    }
    if (!ret_axil)
        errs.push_back("no s_axilite pragma for port=return (the control registers)");
    if (!ctrl_hs)
        errs.push_back("no ap_ctrl_hs pragma for port=return (regs.h describes ap_ctrl_hs)");

    std::map<unsigned long, std::string> used;   // offset -> argument
    std::map<std::string, std::string> claimed;  // register -> argument
    unsigned long end = 0;                       // end of the last argument's slot
    for (const auto& param : params) {
        const std::string& name = param.name;
        if (maxi.count(name)) {
            // A memory port: no register of its own (m_axi offset=off, base
            // address 0); its plane's address is the scalar argument <p>_addr,
            // which the core sees and checks.
            const Pragma& m = *maxi[name].front();
            if (!m.kv.count("offset") || m.kv.at("offset") != "off")
                errs.push_back("m_axi argument '" + name +
                               "' must have offset=off: with an offset register the core "
                               "never sees the address and cannot check it");
            if (axil.count(name))
                errs.push_back("m_axi argument '" + name +
                               "' also has an s_axilite register (its address is " + name +
                               "_addr)");
            const auto addr = std::find_if(params.begin(), params.end(), [&](const Param& q) {
                return q.name == name + "_addr" && !q.pointer;
            });
            if (addr == params.end())
                errs.push_back("m_axi argument '" + name + "' has no address argument '" + name +
                               "_addr'");
            continue;
        }
        if (!axil.count(name)) {
            errs.push_back("argument '" + name + "' has no s_axilite pragma");
            continue;
        }
        if (axil[name].size() != 1) {
            errs.push_back("argument '" + name + "' has several s_axilite pragmas");
            continue;
        }
        const Pragma& p = *axil[name].front();
        if (!p.kv.count("bundle") || p.kv.at("bundle") != "control")
            errs.push_back("argument '" + name + "' is not in s_axilite bundle control");
        if (!p.kv.count("offset")) {
            errs.push_back("argument '" + name + "' has no explicit offset=");
            continue;
        }
        unsigned long off = 0;
        try {
            off = std::stoul(p.kv.at("offset"), nullptr, 0);
        } catch (const std::exception&) {
            errs.push_back("argument '" + name + "': cannot read offset=" + p.kv.at("offset"));
            continue;
        }
        const bool output = param.pointer;  // a pointer to a scalar on s_axilite only
        const std::string reg = "ZT_REG_" + upper(name);
        end = std::max(end, off + 8);
        if (off % 8 != 0)
            errs.push_back("argument '" + name + "' at " + hex(off) + " is not 8-byte aligned");
        if (off < 0x10 || off >= span)
            errs.push_back("argument '" + name + "' at " + hex(off) +
                           " is outside the argument block 0x10.." + hex(span));
        if (used.count(off))
            errs.push_back("arguments '" + used[off] + "' and '" + name + "' share offset " +
                           hex(off));
        used[off] = name;
        if (!arg_regs.count(reg)) {
            errs.push_back("argument '" + name + "' at " + hex(off) + ": regs.h has no " + reg);
            continue;
        }
        claimed[reg] = name;
        if (arg_regs[reg] != off)
            errs.push_back("argument '" + name + "': HLS offset " + hex(off) + ", regs.h " + reg +
                           " = " + hex(arg_regs[reg]));
        if (output) {
            // Vitis HLS: "Control signal of <o>", bit 0 <o>_ap_vld, at data + 4.
            const std::string ctrl = reg + "_CTRL";
            if (!arg_regs.count(ctrl)) {
                errs.push_back("output argument '" + name + "': regs.h has no " + ctrl +
                               " (its ap_vld control register at " + hex(off + 4) + ")");
            } else {
                claimed[ctrl] = name;
                if (arg_regs[ctrl] != off + 4)
                    errs.push_back("output argument '" + name + "': regs.h " + ctrl + " = " +
                                   hex(arg_regs[ctrl]) + ", Vitis HLS puts it at " + hex(off + 4));
            }
        }
    }
    if (errs.empty() && end != span)
        errs.push_back("regs.h ZT_REG_SPAN = " + hex(span) +
                       ", but the last argument's slot ends at " + hex(end));
    for (const auto& [port, list] : axil) {
        if (std::find_if(params.begin(), params.end(),
                         [&](const Param& p) { return p.name == port; }) == params.end())
            errs.push_back("s_axilite pragma for '" + port +
                           "', which is not an argument of zt_core");
        (void)list;
    }
    for (const auto& [reg, off] : arg_regs) {
        if (!claimed.count(reg))
            errs.push_back("regs.h " + reg + " = " + hex(off) +
                           " is not the offset of any argument of the HLS top");
    }

    // 32-bit addresses: a 64-bit pointer would take 12 bytes and shift the map.
    const std::regex addr32("^\\s*config_interface\\b[^\\n#]*-m_axi_addr64\\s*=?\\s*(false|0)\\b",
                            std::regex::multiline);
    if (!std::regex_search(tcl, addr32))
        errs.push_back(
            "run_hls.tcl does not set config_interface -m_axi_addr64=false "
            "(32-bit AXI addresses, as the 32-bit plane-address registers assume)");
    return errs;
}

// The parsed regs.h values must be the compiled ones (guards the parser).
std::vector<std::string> check_parser_against_compiler(const std::string& regs) {
    std::vector<std::string> errs;
    std::map<std::string, unsigned long> parsed;
    for (const auto& r : regs_defines(regs))
        parsed[r.name] = r.value;
#define ZT_COMPILED(r) \
    { #r, static_cast < unsigned long>(r) }
    const std::pair<const char*, unsigned long> compiled[] = {
        ZT_COMPILED(ZT_REG_CTRL),         ZT_COMPILED(ZT_REG_GIE),
        ZT_COMPILED(ZT_REG_IER),          ZT_COMPILED(ZT_REG_ISR),
        ZT_COMPILED(ZT_REG_WIDTH),        ZT_COMPILED(ZT_REG_HEIGHT),
        ZT_COMPILED(ZT_REG_SRC_STRIDE),   ZT_COMPILED(ZT_REG_BLUR_STRIDE),
        ZT_COMPILED(ZT_REG_MAG_STRIDE),   ZT_COMPILED(ZT_REG_THETA_STRIDE),
        ZT_COMPILED(ZT_REG_COEF01),       ZT_COMPILED(ZT_REG_COEF23),
        ZT_COMPILED(ZT_REG_PLANES),       ZT_COMPILED(ZT_REG_SRC_ADDR),
        ZT_COMPILED(ZT_REG_BLUR_ADDR),    ZT_COMPILED(ZT_REG_MAG_ADDR),
        ZT_COMPILED(ZT_REG_THETA_ADDR),   ZT_COMPILED(ZT_REG_IDENT),
        ZT_COMPILED(ZT_REG_IDENT_CTRL),   ZT_COMPILED(ZT_REG_VERSION),
        ZT_COMPILED(ZT_REG_VERSION_CTRL), ZT_COMPILED(ZT_REG_SPAN),
    };
#undef ZT_COMPILED
    for (const auto& [name, value] : compiled) {
        if (!parsed.count(name) || parsed[name] != value)
            errs.push_back(std::string("parser: ") + name + " parsed as " +
                           (parsed.count(name) ? hex(parsed[name]) : "missing") +
                           ", compiled value " + hex(value));
    }
    return errs;
}

struct Alteration {
    const char* what;
    int file;  // 0 hls, 1 regs, 2 tcl
    const char* pattern;
    const char* replacement;
};

int self_test(const std::string& hls, const std::string& regs, const std::string& tcl) {
    int bad = 0;
    if (!check(hls, regs, tcl).empty()) {
        std::printf("FAIL self-test: the unaltered sources do not pass\n");
        return 1;
    }
    const Alteration alts[] = {
        {"one offset moved", 0, "(port = height bundle = control offset = )0x18", "$010x1c"},
        {"two offsets swapped", 0,
         "(port = src_stride bundle = control offset = )0x20([\\s\\S]*port = blur_stride bundle "
         "= control offset = )0x28",
         "$010x28$020x20"},
        {"an address moved onto another register", 0,
         "(port = theta_addr bundle = control offset = )0x70", "$010x68"},
        {"an argument's pragma removed", 0,
         "#pragma HLS INTERFACE mode = s_axilite port = coef23[^\\n]*\\n", ""},
        {"an argument's explicit offset removed", 0,
         "(port = planes bundle = control) offset = 0x50", "$01"},
        {"an argument moved to another bundle", 0, "(port = mag_stride bundle = )control",
         "$01ctl2"},
        {"an argument added without a pragma", 0, "(\\bvoid\\s+zt_core\\s*\\()",
         "$01uint32_t extra, "},
        {"the block protocol changed", 0, "mode = ap_ctrl_hs port = return",
         "mode = ap_ctrl_chain port = return"},
        {"a memory port given an offset register", 0, "(port = src bundle = gmem_src offset = )off",
         "$01slave"},
        {"a memory port also on s_axilite", 0,
         "(#pragma HLS INTERFACE mode = s_axilite port = theta_addr)",
         "#pragma HLS INTERFACE mode = s_axilite port = theta bundle = control offset = 0x88\n$01"},
        {"a plane's address argument dropped", 0, "uint32_t mag_addr,\\s*", ""},
        {"a register moved in regs.h", 1, "(#define ZT_REG_MAG_ADDR\\s+)0x68", "$010x78"},
        {"a register added to regs.h", 1, "(#define ZT_REG_SPAN)",
         "#define ZT_REG_EXTRA 0x74\n$01"},
        {"a register dropped from regs.h", 1, "#define ZT_REG_COEF23[^\\n]*\\n", ""},
        {"the span shrunk under the arguments", 1, "(#define ZT_REG_SPAN\\s+)0x88", "$010x60"},
        {"the span cut inside the last register", 1, "(#define ZT_REG_SPAN\\s+)0x88", "$010x84"},
        {"the span larger than the registers", 1, "(#define ZT_REG_SPAN\\s+)0x88", "$010x100"},
        {"an output moved", 0, "(port = ident bundle = control offset = )0x78", "$010x90"},
        {"an output's control register dropped from regs.h", 1,
         "#define ZT_REG_VERSION_CTRL[^\\n]*\\n", ""},
        {"an output's control register not 4 bytes above its data", 1,
         "(#define ZT_REG_IDENT_CTRL\\s+)0x7c", "$010x74"},
        {"an output made an m_axi pointer", 0,
         "(#pragma HLS INTERFACE mode = s_axilite port = version[^\\n]*\\n)",
         "$01#pragma HLS INTERFACE mode = m_axi port = version bundle = gmem_v offset = off\n"},
        {"the handshake block moved", 1, "(#define ZT_REG_ISR\\s+)0x0c", "$010x10"},
        {"64-bit addresses", 2, "-m_axi_addr64=false", "-m_axi_addr64=true"},
    };
    for (const auto& a : alts) {
        std::string t[3] = {hls, regs, tcl};
        const std::string altered =
            std::regex_replace(t[a.file], std::regex(a.pattern), a.replacement);
        if (altered == t[a.file]) {
            std::printf("FAIL self-test: alteration '%s' did not apply (pattern not found)\n",
                        a.what);
            ++bad;
            continue;
        }
        t[a.file] = altered;
        const auto errs = check(t[0], t[1], t[2]);
        if (errs.empty()) {
            std::printf("FAIL self-test: alteration '%s' was NOT detected\n", a.what);
            ++bad;
        } else {
            std::printf("ok   self-test: '%s' detected: %s\n", a.what, errs.front().c_str());
        }
    }
    std::printf("regmap self-test: %zu alterations, %d undetected or inapplicable\n",
                sizeof alts / sizeof alts[0], bad);
    return bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    std::string hls_path, regs_path, tcl_path;
    bool selftest = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--self-test")
            selftest = true;
        else if (a == "--hls" && i + 1 < argc)
            hls_path = argv[++i];
        else if (a == "--regs" && i + 1 < argc)
            regs_path = argv[++i];
        else if (a == "--tcl" && i + 1 < argc)
            tcl_path = argv[++i];
        else {
            std::fprintf(stderr, "usage: %s --hls FILE --regs FILE --tcl FILE [--self-test]\n",
                         argv[0]);
            return 2;
        }
    }
    if (hls_path.empty() || regs_path.empty() || tcl_path.empty()) {
        std::fprintf(stderr, "usage: %s --hls FILE --regs FILE --tcl FILE [--self-test]\n",
                     argv[0]);
        return 2;
    }
    try {
        const std::string hls = read_file(hls_path), regs = read_file(regs_path),
                          tcl = read_file(tcl_path);
        if (selftest)
            return self_test(hls, regs, tcl);
        std::vector<std::string> errs = check_parser_against_compiler(regs);
        const auto more = check(hls, regs, tcl);
        errs.insert(errs.end(), more.begin(), more.end());
        for (const auto& e : errs)
            std::printf("MISMATCH %s\n", e.c_str());
        if (!errs.empty()) {
            std::printf("regmap: %s and %s DISAGREE (%zu problem(s))\n", hls_path.c_str(),
                        regs_path.c_str(), errs.size());
            return 1;
        }
        std::vector<std::string> ignored;
        std::printf(
            "regmap: all %zu arguments of zt_core sit at their regs.h offsets "
            "(%zu INTERFACE pragmas read)\n",
            top_parameters(hls, ignored).size(), interface_pragmas(hls).size());
        return 0;
    } catch (const std::exception& e) {
        std::printf("FAIL: %s\n", e.what());
        return 1;
    }
}
