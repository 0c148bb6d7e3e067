#include "camera/json_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "core/json_document.hpp"
#include "core/regular_file.hpp"
#include "core/quoted.hpp"

namespace arapgs {

Json read_json_file(const std::string& path) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_json_document(text, path);
}

std::optional<double> optional_number(const Json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) throw InputError(where + ": '" + key + "' must be a number, got " + excerpt(it->dump(), kMaxQuotedBytes));
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": '" + key + "' must be finite");
  return v;
}

double required_number(const Json& obj, const char* key, const std::string& where) {
  auto v = optional_number(obj, key, where);
  if (!v) throw InputError(where + ": missing '" + key + "'");
  return *v;
}

std::optional<std::string> optional_string(const Json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  if (!it->is_string()) throw InputError(where + ": '" + key + "' must be a string, got " + excerpt(it->dump(), kMaxQuotedBytes));
  return it->get<std::string>();
}

Eigen::MatrixXd required_matrix(const Json& obj, const char* key, int rows, int cols, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) throw InputError(where + ": missing '" + key + "'");
  std::ostringstream want;
  want << where << ": '" << key << "' must be ";
  if (rows == 1) want << "a list of " << cols << " numbers";
  else want << "a " << rows << "x" << cols << " nested list of numbers";
  const bool vector = rows == 1;
  if (!it->is_array() || int(it->size()) != (vector ? cols : rows)) throw InputError(want.str());
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const Json& row = vector ? *it : (*it)[r];
    if (!row.is_array() || int(row.size()) != cols) throw InputError(want.str());
    for (int c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw InputError(want.str() + ", got " + excerpt(row[c].dump(), kMaxQuotedBytes));
      m(r, c) = row[c].get<double>();
      if (!std::isfinite(m(r, c))) throw InputError(want.str() + " (non-finite value)");
    }
  }
  return m;
}

}  // namespace arapgs
