#pragma once
namespace nook {
// The project version ("0.1.0"), from CMake's project(VERSION).
const char* Version();
}  // namespace nook
