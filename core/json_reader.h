// Reading user JSON with errors that name the file, the field's JSON path, the value and the
// violated constraint ("mission.json: objects[1].z_max_m = 5: must be greater than z_min_m (9)"),
// the way pbrt reports file:line for scene files. Unknown keys are errors with a suggestion.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace nook {

// A view of one JSON value together with its path ("objects[2]") and its file.
class JsonReader {
 public:
  JsonReader(const nlohmann::json& value, std::string file, std::string path = "");

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  // "objects[2].z_max_m" for a key of this object ("z_max_m" at the root).
  std::string PathOf(const std::string& key) const;

  bool Has(const std::string& key) const;
  // Child readers; Required* throw when the key is absent.
  JsonReader Child(const std::string& key) const;
  JsonReader Element(size_t index) const;
  size_t Size() const;  // of an array

  // Throws nook::InputError "<file>: <path>: <message>".
  [[noreturn]] void Fail(const std::string& message) const;
  [[noreturn]] void FailAt(const std::string& key, const std::string& message) const;

  // Type checks of this value.
  void ExpectObject() const;
  void ExpectArray() const;
  // Every key of this object must be one of `allowed`; else the error names the key and the
  // nearest allowed one ("unknown key \"z_max\" (did you mean \"z_max_m\"?)").
  void ExpectOnlyKeys(const std::set<std::string>& allowed) const;

  // Scalars: finite numbers only (NaN, inf and strings are rejected with the path). A number whose
  // key ends in `_m` (also inside arrays: "takeoff_m[0]") is a length or coordinate in metres and
  // must lie within +-kMaxCoordinateM (proxy.offset_m: kMaxCrsCoordinateM; core/limits.h).
  // Strings holding a NUL character are refused.
  double Number(const std::string& key) const;
  double Number(const std::string& key, double default_value) const;
  std::optional<double> OptionalNumber(const std::string& key) const;
  int Integer(const std::string& key) const;
  int Integer(const std::string& key, int default_value) const;
  bool Bool(const std::string& key, bool default_value) const;
  std::string String(const std::string& key) const;
  std::string String(const std::string& key, const std::string& default_value) const;

  // Fixed-size number arrays: [x, y] and [x, y, z].
  Eigen::Vector2d Vector2(const std::string& key) const;
  Eigen::Vector3d Vector3(const std::string& key) const;
  std::vector<Eigen::Vector2d> Vector2List(const std::string& key) const;
  std::vector<Eigen::Vector3d> Vector3List(const std::string& key) const;
  std::vector<double> NumberList(const std::string& key) const;

  // Range checks that raise the standard message with the value.
  double Positive(const std::string& key) const;                         // > 0
  double InRange(const std::string& key, double lo, double hi, bool hi_open) const;  // [lo, hi] or [lo, hi)

 private:
  double AsNumber(const nlohmann::json& value, const std::string& path) const;
  std::vector<double> AsNumberArray(const nlohmann::json& value, const std::string& path,
                                    size_t expected_size) const;

  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
};

// The allowed key closest to `key` by edit distance, or "" when none is close.
std::string NearestKey(const std::string& key, const std::set<std::string>& allowed);

// A JSON value's printed form for messages, shortened to ~40 characters.
std::string ShortJson(const nlohmann::json& value);

}  // namespace nook
