#include "fctool/fc_json.hpp"

#include <cmath>
#include <cstdio>

namespace delassus {

std::string JsonQuote(const std::string &s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += (char)c;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += (char)c;
    }
  }
  return out + "\"";
}

JsonLine &JsonLine::raw(const char *key, const std::string &json) {
  if (!body_.empty()) body_ += ", ";
  body_ += JsonQuote(key) + ": " + json;
  return *this;
}

JsonLine &JsonLine::add(const char *key, const std::string &value) { return raw(key, JsonQuote(value)); }

JsonLine &JsonLine::add(const char *key, double value) {
  if (!std::isfinite(value)) return raw(key, "null");
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", value);
  return raw(key, buf);
}

JsonLine &JsonLine::add(const char *key, long value) { return raw(key, std::to_string(value)); }

JsonLine &JsonLine::add(const char *key, bool value) { return raw(key, value ? "true" : "false"); }

} // namespace delassus
