#pragma once
// A field's description as a field type's parser reads it.
//
// A schema field is a JSON object: the keys every field has ("path", "type", "slice") and the
// type's own attributes. Attributes gives typed access with the errors a user should see,
// "WHERE: \"units\" must be \"rad\" or \"deg\", not \"grad\"", where WHERE names the field (for
// example "the schema field /angle"). Every getter marks its key as read, so that the schema can
// reject keys nobody read, with a did-you-mean, once the type has parsed its attributes.

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "eq/action/json.hpp"

namespace eq::action {

class Attributes {
 public:
  // `field` must outlive this object.
  Attributes(const Json& field, std::string where);

  const std::string& where() const { return m_where; }
  bool has(const std::string& key) const;

  // The value as it is, for attributes of any shape (a calibration matrix); null when absent.
  const Json* find(const std::string& key);
  // A string; none when the key is absent.
  std::optional<std::string> text(const std::string& key);
  // One of a closed set of names; `fallback` when the key is absent.
  std::string choice(const std::string& key, const std::vector<std::string>& names,
                     const std::string& fallback);
  // A finite number; none when the key is absent.
  std::optional<double> number(const std::string& key);
  // [lo, hi] in finite numbers with lo < hi; none when the key is absent.
  std::optional<std::pair<double, double>> interval(const std::string& key);
  // [begin, end] in integers with 0 <= begin < end; none when the key is absent.
  std::optional<std::pair<std::size_t, std::size_t>> index_range(const std::string& key);

  // Throws "WHERE: \"KEY\" must be EXPECTED, not VALUE".
  [[noreturn]] void bad(const std::string& key, const std::string& expected) const;
  // Throws for the first key not read yet, naming `type` and suggesting one of `known`.
  void check_all_read(const std::string& type, const std::vector<std::string>& known) const;

 private:
  const Json& value(const std::string& key);

  const Json& m_field;
  std::string m_where;
  std::set<std::string> m_read;
};

}  // namespace eq::action
