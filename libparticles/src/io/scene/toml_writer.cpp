// Writing a resolved scene as TOML: the writer, and TOML's float and string spellings.
#include "io/scene/toml_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace particles::detail {

std::string formatTomlFloat(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return std::signbit(value) ? "-inf" : "inf";
    // Shortest round trip; plain digits rather than an exponent while they stay short, so a
    // stiffness reads 100000.0, not 1e+05 (both are exact: to_chars round-trips in either format).
    char buf[400];
    auto res = std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::fixed);
    if (res.ec != std::errc{} || res.ptr - buf > 17)
        res = std::to_chars(buf, buf + sizeof(buf), value);
    std::string out(buf, res.ptr);
    // TOML needs a '.' or an exponent to read a float: 1 → 1.0, 1e+20 stays.
    if (out.find_first_of(".eE") == std::string::npos) out += ".0";
    return out;
}

std::string quoteTomlString(std::string_view text) {
    std::string out;
    out.reserve(text.size() + 2);
    out += '"';
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\b': out += "\\b"; break;
        case '\t': out += "\\t"; break;
        case '\n': out += "\\n"; break;
        case '\f': out += "\\f"; break;
        case '\r': out += "\\r"; break;
        default:
            if (c < 0x20 || c == 0x7F) {
                char buf[8];
                std::snprintf(buf, sizeof(buf), "\\u%04X", static_cast<unsigned>(c));
                out += buf;
            } else {
                out += ch;
            }
        }
    }
    out += '"';
    return out;
}

namespace scene_io {

void TomlWriter::header(std::string_view name, bool array_of_tables) {
    if (!m_out.empty()) m_out += '\n';
    m_out += array_of_tables ? "[[" : "[";
    m_out += name;
    m_out += array_of_tables ? "]]\n" : "]\n";
}

void TomlWriter::comment(std::string_view text) {
    m_out += "# ";
    m_out += text;
    m_out += '\n';
}

void TomlWriter::raw(std::string_view key, std::string_view value) {
    m_out += key;
    m_out += " = ";
    m_out += value;
    m_out += '\n';
}

} // namespace scene_io

} // namespace particles::detail
