#include "renderer/world_detail.h"

#include <cstring>
#include <fstream>
#include <string>

namespace nook {

bool TextureAsksForWorldDetail(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return false;
  auto byte = [&file]() -> int {
    const int c = file.get();
    return c == std::char_traits<char>::eof() ? -1 : c;
  };
  if (byte() != 0xFF || byte() != 0xD8) return false;  // SOI
  const size_t marker_size = std::strlen(kWorldDetailMarker);
  // Header segments (APPn, COM, DQT, SOF...) each declare their length; image data starts at SOS.
  for (int segment = 0; segment < 64; ++segment) {
    if (byte() != 0xFF) return false;
    int type = byte();
    while (type == 0xFF) type = byte();  // fill bytes
    if (type < 0 || type == 0xDA || type == 0xD9) return false;  // SOS, EOI: no comment before the data
    const int high = byte(), low = byte();
    if (high < 0 || low < 0) return false;
    const int length = (high << 8) | low;  // includes its own two bytes
    if (length < 2) return false;
    const size_t payload = static_cast<size_t>(length - 2);
    if (type == 0xFE && payload == marker_size) {
      std::string text(payload, '\0');
      if (!file.read(text.data(), static_cast<std::streamsize>(payload))) return false;
      if (text == kWorldDetailMarker) return true;
      continue;
    }
    if (!file.seekg(static_cast<std::streamoff>(payload), std::ios::cur)) return false;
  }
  return false;
}

}  // namespace nook
