#pragma once
// Model files changed as a user changes them, for the tests: one key of one table set to a TOML
// value by editing the text (the model reader then reads the result, so a change is tested through
// the file format, not through the Model struct), and the sedan of docs/synth.md ("Advice") built
// from models/car_like_heading.toml that way.
#include <cstddef>
#include <fstream>
#include <iterator>
#include <string>

namespace spoofguard::test_support {

/// `toml` with `key` ("table.key", one level) set to `value`: the key's line replaced when the
/// table has it, else added under the table's header, else the table appended.
inline std::string with_setting(std::string toml, const std::string& dotted_key, const std::string& value) {
  const std::size_t dot = dotted_key.find('.');
  const std::string table = dotted_key.substr(0, dot), key = dotted_key.substr(dot + 1);
  const std::string line = key + " = " + value;
  const std::string header = "[" + table + "]";
  std::size_t at = toml.find("\n" + header);
  if (toml.compare(0, header.size(), header) == 0) at = 0;
  if (at == std::string::npos) return toml + "\n" + header + "\n" + line + "\n";
  const std::size_t body = toml.find('\n', at + 1);
  if (body == std::string::npos) return toml + "\n" + line + "\n";
  std::size_t end = toml.find("\n[", body);
  if (end == std::string::npos) end = toml.size();
  for (std::size_t start = body + 1; start < end;) {
    std::size_t stop = toml.find('\n', start);
    if (stop == std::string::npos || stop > end) stop = end;
    const std::string current = toml.substr(start, stop - start);
    const std::size_t name_end = current.find_first_of(" =");
    if (current.compare(0, name_end, key) == 0 && name_end == key.size()) {
      return toml.replace(start, stop - start, line);
    }
    start = stop + 1;
  }
  return toml.insert(body + 1, line + "\n");
}

/// models/car_like_heading.toml as a sedan at 54 km/h: wheelbase 2.7 m and v_max 15 m/s, values
/// typical of a passenger car, not taken from any vehicle's data; the sample time `dt` and
/// A_f = a_f I (the heading measured and trusted, the position attacked).
inline std::string sedan_54kmh_model_text(double dt, double a_f) {
  std::ifstream in(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string f = std::to_string(a_f);
  text = with_setting(text, "model.name", "\"sedan\"");
  text = with_setting(text, "model.dt", std::to_string(dt));
  text = with_setting(text, "vehicle.wheelbase", "2.7");
  text = with_setting(text, "vehicle.v_max", "15.0");
  return with_setting(text, "sensors.A_f", "[[" + f + ", 0, 0], [0, " + f + ", 0], [0, 0, " + f + "]]");
}

}  // namespace spoofguard::test_support
