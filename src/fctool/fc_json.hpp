// One-line JSON objects for machine-read program output (delassus-fc -fc_json).
#pragma once

#include <string>

namespace delassus {

class JsonLine {
public:
  JsonLine &add(const char *key, const std::string &value);
  JsonLine &add(const char *key, const char *value) { return add(key, std::string(value)); }
  JsonLine &add(const char *key, double value); // NaN and Inf become null
  JsonLine &add(const char *key, long value);
  JsonLine &add(const char *key, bool value);
  std::string str() const { return "{" + body_ + "}"; }

private:
  JsonLine &raw(const char *key, const std::string &json);
  std::string body_;
};

// s as a quoted JSON string.
std::string JsonQuote(const std::string &s);

} // namespace delassus
