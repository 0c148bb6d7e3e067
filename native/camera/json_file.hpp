// Reading JSON camera files with messages that name the file, the entry and
// the field. Internal to the camera area (keeps nlohmann out of public headers).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace arapgs {

using Json = nlohmann::json;

// Parses `path`; a syntax error becomes InputError("path: malformed JSON at line L, column C: ...").
Json read_json_file(const std::string& path);

// Typed field access; `where` names the file and entry for messages.
std::optional<double> optional_number(const Json& obj, const char* key, const std::string& where);
double required_number(const Json& obj, const char* key, const std::string& where);
std::optional<std::string> optional_string(const Json& obj, const char* key, const std::string& where);
// A rows x cols nested array of numbers.
Eigen::MatrixXd required_matrix(const Json& obj, const char* key, int rows, int cols, const std::string& where);

}  // namespace arapgs
