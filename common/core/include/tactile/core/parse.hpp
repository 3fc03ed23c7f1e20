#pragma once
// Small parsers every process needs for command arguments and the environment; each throws InvalidInput
// naming what was wrong.
#include <string>
#include <vector>

namespace tactile {

/// The whitespace-separated words of `s` ("lift 50" -> {"lift", "50"}).
std::vector<std::string> words(const std::string& s);

/// A finite number that is all of `s`; throws InvalidInput "<what>: '<s>' is not a number" otherwise.
double parse_number(const std::string& s, const std::string& what);

/// The DDS domain id from ROS_DOMAIN_ID (0 when unset or empty). Throws InvalidInput if it is not an integer
/// in 0..232 (the range ROS 2 and both DDS vendors accept).
int domain_from_environment();

}  // namespace tactile
