#pragma once
#include <string>
#include <string_view>

namespace spoofguard::models {

/// A model's name becomes the C++ namespace spoofguard::gains::<name> and the file name
/// <name>_gains.hpp of its generated header. Returns what is wrong with `name` for that
/// ("starting with a letter or '_'", "not a keyword or a name the header uses", ...), or an empty
/// string when it is usable.
std::string model_name_problem(std::string_view name);

}  // namespace spoofguard::models
