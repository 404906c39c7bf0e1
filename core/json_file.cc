#include "core/json_file.h"

#include <vector>
#include <set>

#include "core/error.h"
#include "core/file_util.h"

namespace nook {
using nlohmann::json;

namespace {

// "<file>:<line>:<column>" of byte `offset` of `text` (1-based).
std::string Position(const std::string& text, const std::string& file, size_t offset) {
  offset = std::min(offset, text.size());
  int line = 1, column = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

// Refuses nesting deeper than kMaxJsonDepth; strings are skipped so brackets in them do not count.
void CheckDepth(const std::string& text, const std::string& file) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        throw InputError(Position(text, file, i) + ": invalid JSON: nested deeper than " +
                         std::to_string(kMaxJsonDepth) + " levels");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

// The open objects and arrays while parsing, for the path of a duplicate key.
struct Frame {
  bool is_object = false;
  std::set<std::string> keys;
  std::string key;     // the object's current key
  size_t elements = 0;  // the array's elements so far
};

std::string PathOf(const std::vector<Frame>& frames, const std::string& key) {
  std::string path;
  for (size_t i = 0; i + 1 < frames.size(); ++i) {
    if (frames[i].is_object) path += (path.empty() ? "" : ".") + frames[i].key;
    else path += "[" + std::to_string(frames[i].elements) + "]";
  }
  return path + (path.empty() ? "" : ".") + key;
}

// nlohmann's message without its "[json.exception.parse_error.101] parse error at line 1, column 2: ".
std::string Reason(const std::string& what) {
  for (const char* marker : {"syntax error", "invalid string", "invalid number", "invalid literal"}) {
    const size_t at = what.find(marker);
    if (at != std::string::npos) return what.substr(at);
  }
  const size_t colon = what.rfind("]: ");
  return colon == std::string::npos ? what : what.substr(colon + 3);
}

}  // namespace

json ParseJsonStrict(const std::string& text, const std::string& file) {
  CheckDepth(text, file);
  std::vector<Frame> frames;
  auto count_element = [&frames] {
    if (!frames.empty() && !frames.back().is_object) ++frames.back().elements;
  };
  const json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        frames.push_back(Frame{event == json::parse_event_t::object_start});
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        Frame& frame = frames.back();
        if (!frame.keys.insert(key).second) {
          throw InputError(file + ": " + PathOf(frames, key) + ": duplicate key \"" + key +
                           "\" (each key may appear once)");
        }
        frame.key = key;
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames.pop_back();
        count_element();
        break;
      case json::parse_event_t::value:
        count_element();
        break;
    }
    return true;
  };
  try {
    return json::parse(text, callback);
  } catch (const json::parse_error& error) {
    // nlohmann's byte is one past the offending character.
    throw InputError(Position(text, file, error.byte > 0 ? error.byte - 1 : 0) + ": invalid JSON: " +
                     Reason(error.what()));
  } catch (const json::out_of_range& error) {
    // 406: a number that overflows a double ("1e400"); nlohmann gives the token, not its place.
    const std::string what = error.what();
    const size_t open = what.find('\''), close = what.rfind('\'');
    if (open != std::string::npos && close > open) {
      const std::string token = what.substr(open + 1, close - open - 1);
      const size_t at = text.find(token);
      throw InputError(Position(text, file, at == std::string::npos ? 0 : at) + ": invalid JSON: number " + token +
                       " is out of range (|x| < 1.8e308)");
    }
    throw InputError(file + ": invalid JSON: " + Reason(what));
  } catch (const json::exception& error) {
    throw InputError(file + ": invalid JSON: " + Reason(error.what()));
  }
}

json ReadJsonFile(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes) {
  CheckRegularFile(path, what, max_bytes);
  return ParseJsonStrict(ReadFile(path, max_bytes), path.string());
}

}  // namespace nook
