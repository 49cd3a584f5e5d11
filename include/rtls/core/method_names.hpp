// The valid method names as one text, for error messages that list the choices.
#pragma once

#include <string>

namespace rtls {

/// "trilateration, ls, …": every method name, or with one_shot those of the one-shot solvers only.
std::string method_list(bool one_shot = false);

}  // namespace rtls
