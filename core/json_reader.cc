#include "core/json_reader.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/limits.h"

namespace nook {
using nlohmann::json;

namespace {
const char* TypeName(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::discarded: return "invalid";
    default: return "a number";
  }
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> previous(b.size() + 1), current(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}
}  // namespace

std::string ShortJson(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

std::string NearestKey(const std::string& key, const std::set<std::string>& allowed) {
  std::string best;
  size_t best_distance = std::max<size_t>(3, key.size() / 2) + 1;
  for (const std::string& candidate : allowed) {
    size_t distance = EditDistance(key, candidate);
    // A key that is a prefix of a valid one ("z_max" for "z_max_m") is the likeliest typo.
    if (candidate.rfind(key, 0) == 0 || key.rfind(candidate, 0) == 0) distance = std::min<size_t>(distance, 1);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

JsonReader::JsonReader(const json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

std::string JsonReader::PathOf(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

namespace {
// "objects[1].sides" + "= 2: must be ..." reads "objects[1].sides = 2: must be ...".
std::string JoinPathAndMessage(const std::string& path, const std::string& message) {
  return message.rfind("= ", 0) == 0 ? path + " " + message : path + ": " + message;
}
}  // namespace

void JsonReader::Fail(const std::string& message) const {
  throw InputError(file_ + ": " + JoinPathAndMessage(path_.empty() ? "(root)" : path_, message));
}

void JsonReader::FailAt(const std::string& key, const std::string& message) const {
  throw InputError(file_ + ": " + JoinPathAndMessage(PathOf(key), message));
}

void JsonReader::ExpectObject() const {
  if (!value_->is_object()) Fail(std::string("must be an object, got ") + TypeName(*value_));
}

void JsonReader::ExpectArray() const {
  if (!value_->is_array()) Fail(std::string("must be an array, got ") + TypeName(*value_));
}

void JsonReader::ExpectOnlyKeys(const std::set<std::string>& allowed) const {
  ExpectObject();
  for (const auto& [key, unused] : value_->items()) {
    if (allowed.count(key)) continue;
    const std::string nearest = NearestKey(key, allowed);
    std::string message = "unknown key \"" + key + "\"";
    if (!nearest.empty()) message += " (did you mean \"" + nearest + "\"?)";
    throw InputError(file_ + ": " + PathOf(key) + ": " + message);
  }
}

bool JsonReader::Has(const std::string& key) const {
  return value_->is_object() && value_->contains(key);
}

JsonReader JsonReader::Child(const std::string& key) const {
  ExpectObject();
  if (!value_->contains(key)) FailAt(key, "required key is missing");
  return JsonReader(value_->at(key), file_, PathOf(key));
}

JsonReader JsonReader::Element(size_t index) const {
  ExpectArray();
  NOOK_CHECK(index < value_->size());
  return JsonReader(value_->at(index), file_, path_ + "[" + std::to_string(index) + "]");
}

size_t JsonReader::Size() const {
  ExpectArray();
  return value_->size();
}

double JsonReader::AsNumber(const json& value, const std::string& path) const {
  if (!value.is_number()) {
    // nlohmann parses NaN/Infinity literals as invalid JSON, so non-finite numbers arrive as strings.
    throw InputError(file_ + ": " + path + " = " + ShortJson(value) + ": must be a number, got " +
                     TypeName(value));
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) throw InputError(file_ + ": " + path + ": must be a finite number");
  // A key ending in _m is a length or coordinate in metres (core/limits.h).
  std::string key = path;
  while (!key.empty() && key.back() == ']') key.erase(key.rfind('['));
  key = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  if (key.size() > 2 && key.compare(key.size() - 2, 2, "_m") == 0) {
    const double limit = key == "offset_m" ? kMaxCrsCoordinateM : kMaxCoordinateM;
    if (std::abs(number) > limit) {
      std::ostringstream message;
      message << file_ << ": " << path << " = " << ShortJson(value) << ": must be within +-" << limit
              << " m (a length or coordinate in metres; docs/limits.md)";
      throw InputError(message.str());
    }
  }
  return number;
}

double JsonReader::Number(const std::string& key) const {
  return AsNumber(Child(key).value(), PathOf(key));
}

double JsonReader::Number(const std::string& key, double default_value) const {
  return Has(key) ? Number(key) : default_value;
}

std::optional<double> JsonReader::OptionalNumber(const std::string& key) const {
  if (!Has(key)) return std::nullopt;
  return Number(key);
}

int JsonReader::Integer(const std::string& key) const {
  const double number = Number(key);
  if (number != std::floor(number) || std::abs(number) > 1e9) {
    FailAt(key, "= " + ShortJson(value_->at(key)) + ": must be an integer");
  }
  return static_cast<int>(number);
}

int JsonReader::Integer(const std::string& key, int default_value) const {
  return Has(key) ? Integer(key) : default_value;
}

bool JsonReader::Bool(const std::string& key, bool default_value) const {
  if (!Has(key)) return default_value;
  const json& value = value_->at(key);
  if (!value.is_boolean()) {
    FailAt(key, "= " + ShortJson(value) + ": must be true or false, got " + TypeName(value));
  }
  return value.get<bool>();
}

std::string JsonReader::String(const std::string& key) const {
  const json& value = Child(key).value();
  if (!value.is_string()) {
    FailAt(key, "= " + ShortJson(value) + ": must be a string, got " + TypeName(value));
  }
  if (value.get_ref<const std::string&>().find('\0') != std::string::npos) {
    FailAt(key, "contains a NUL character (\\u0000)");
  }
  return value.get<std::string>();
}

std::string JsonReader::String(const std::string& key, const std::string& default_value) const {
  return Has(key) ? String(key) : default_value;
}

std::vector<double> JsonReader::AsNumberArray(const json& value, const std::string& path,
                                              size_t expected_size) const {
  if (!value.is_array() || (expected_size && value.size() != expected_size)) {
    throw InputError(file_ + ": " + path + " = " + ShortJson(value) + ": must be an array of " +
                     (expected_size ? std::to_string(expected_size) + " numbers" : "numbers"));
  }
  std::vector<double> numbers;
  for (size_t i = 0; i < value.size(); ++i) {
    numbers.push_back(AsNumber(value[i], path + "[" + std::to_string(i) + "]"));
  }
  return numbers;
}

Eigen::Vector2d JsonReader::Vector2(const std::string& key) const {
  const auto n = AsNumberArray(Child(key).value(), PathOf(key), 2);
  return {n[0], n[1]};
}

Eigen::Vector3d JsonReader::Vector3(const std::string& key) const {
  const auto n = AsNumberArray(Child(key).value(), PathOf(key), 3);
  return {n[0], n[1], n[2]};
}

std::vector<double> JsonReader::NumberList(const std::string& key) const {
  return AsNumberArray(Child(key).value(), PathOf(key), 0);
}

std::vector<Eigen::Vector2d> JsonReader::Vector2List(const std::string& key) const {
  const JsonReader list = Child(key);
  list.ExpectArray();
  std::vector<Eigen::Vector2d> points;
  for (size_t i = 0; i < list.Size(); ++i) {
    const auto n = AsNumberArray(list.value()[i], list.path() + "[" + std::to_string(i) + "]", 2);
    points.emplace_back(n[0], n[1]);
  }
  return points;
}

std::vector<Eigen::Vector3d> JsonReader::Vector3List(const std::string& key) const {
  const JsonReader list = Child(key);
  list.ExpectArray();
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < list.Size(); ++i) {
    const auto n = AsNumberArray(list.value()[i], list.path() + "[" + std::to_string(i) + "]", 3);
    points.emplace_back(n[0], n[1], n[2]);
  }
  return points;
}

double JsonReader::Positive(const std::string& key) const {
  const double number = Number(key);
  if (!(number > 0)) FailAt(key, "= " + ShortJson(value_->at(key)) + ": must be greater than 0");
  return number;
}

double JsonReader::InRange(const std::string& key, double lo, double hi, bool hi_open) const {
  const double number = Number(key);
  const bool ok = number >= lo && (hi_open ? number < hi : number <= hi);
  if (!ok) {
    std::ostringstream range;
    range << "[" << lo << ", " << hi << (hi_open ? ")" : "]");
    FailAt(key, "= " + ShortJson(value_->at(key)) + ": must be in " + range.str());
  }
  return number;
}

}  // namespace nook
