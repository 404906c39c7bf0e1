// Small helpers for the offline HTML reports (evaluation report, comparison, nook run index).
#pragma once

#include <string>

namespace nook {

// Escapes <, >, & and " so any text is safe inside HTML elements and attribute values.
std::string HtmlEscape(const std::string& text);

}  // namespace nook
