// A YAML node with the key path that leads to it, for readers of YAML files (scenarios, server
// configuration) whose every error names the file, the key path and the problem:
//   site.yaml: anchors[2].position: expected a list of 3 numbers [x, y, z]
// Error is the exception type thrown (constructible from a std::string).
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls::sim {

template <class Error>
class YamlField {
 public:
  YamlField(YAML::Node node, std::string path, std::string_view file)
      : node_(std::move(node)), path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(std::string_view problem) const {
    throw Error(fmt::format("{}: {}: {}", file_, path_.empty() ? "(top level)" : path_, problem));
  }
  bool has(const char* key) const { return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull(); }
  YamlField operator[](const char* key) const {
    if (!node_.IsMap()) fail("expected a mapping");
    return {node_[key], path_.empty() ? key : path_ + "." + key, file_};
  }
  YamlField at(size_t i) const { return {node_[i], fmt::format("{}[{}]", path_, i), file_}; }
  size_t size() const { return node_.size(); }
  const YAML::Node& node() const { return node_; }

  /// Every key of this mapping must be one of `keys` (a misspelt key is an error, not ignored).
  void allow(std::initializer_list<std::string_view> keys) const {
    if (!node_.IsMap()) fail("expected a mapping");
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) fail("keys must be plain names, not lists or mappings");
      const auto k = kv.first.as<std::string>();
      if (std::find(keys.begin(), keys.end(), k) == keys.end())
        (*this)[k.c_str()].fail(fmt::format("unknown key (expected one of: {})", fmt::join(keys, ", ")));
    }
  }
  YamlField sequence(const char* key) const {
    YamlField f = (*this)[key];
    if (!f.node_.IsSequence()) f.fail("expected a list");
    return f;
  }

  double number() const {
    if (!node_.IsScalar()) fail("expected a number");
    double v = 0;
    try {
      v = node_.as<double>();
    } catch (const YAML::Exception&) {
      fail(fmt::format("expected a number, got '{}'", node_.Scalar()));
    }
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double number(const char* key, double fallback) const {
    return has(key) ? (*this)[key].number() : fallback;
  }
  double required_number(const char* key) const {
    if (!has(key)) (*this)[key].fail("missing");
    return (*this)[key].number();
  }
  double positive(const char* key, double fallback) const {
    const double v = number(key, fallback);
    if (v <= 0.0) (*this)[key].fail("must be > 0");
    return v;
  }
  double non_negative(const char* key, double fallback) const {
    const double v = number(key, fallback);
    if (v < 0.0) (*this)[key].fail("must be >= 0");
    return v;
  }
  double probability(const char* key, double fallback) const {
    const double v = number(key, fallback);
    if (v < 0.0 || v > 1.0) (*this)[key].fail("must be in [0, 1]");
    return v;
  }
  std::string text() const {
    if (!node_.IsScalar()) fail("expected a text");
    return node_.Scalar();
  }
  std::string text(const char* key, std::string fallback) const {
    return has(key) ? (*this)[key].text() : std::move(fallback);
  }
  std::string required_text(const char* key) const {
    if (!has(key)) (*this)[key].fail("missing");
    return (*this)[key].text();
  }
  bool boolean(const char* key, bool fallback) const {
    if (!has(key)) return fallback;
    const YamlField f = (*this)[key];
    try {
      return f.node_.template as<bool>();
    } catch (const YAML::Exception&) {
      f.fail("expected true or false");
    }
  }
  Vec3 vec3() const {
    if (!node_.IsSequence() || node_.size() != 3) fail("expected a list of 3 numbers [x, y, z]");
    return {at(0).number(), at(1).number(), at(2).number()};
  }
  Vec2 vec2(const char* key) const {
    const YamlField f = (*this)[key];
    if (!has(key)) f.fail("missing");
    if (!f.node_.IsSequence() || f.node_.size() != 2) f.fail("expected a list of 2 numbers [x, y]");
    return {f.at(0).number(), f.at(1).number()};
  }
  Vec3 vec3(const char* key) const {
    if (!has(key)) (*this)[key].fail("missing");
    return (*this)[key].vec3();
  }
  template <class E>
  E choice(const char* key, E fallback, std::initializer_list<std::pair<std::string_view, E>> names) const {
    if (!has(key)) return fallback;
    const std::string s = (*this)[key].text();
    for (const auto& [n, e] : names)
      if (n == s) return e;
    std::vector<std::string_view> all;
    for (const auto& kv : names) all.push_back(kv.first);
    (*this)[key].fail(fmt::format("unknown value '{}' (expected one of: {})", s, fmt::join(all, ", ")));
  }

 private:
  YAML::Node node_;
  std::string path_;
  std::string_view file_;
};

}  // namespace rtls::sim
