#include "eq/action/document_reader.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>

#include "eq/action/transform_list.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

using eq::test::error_of;

// A file in the temporary folder, removed at the end of the test.
class TempFile {
 public:
  explicit TempFile(const std::string& text) {
    static int count = 0;
    m_path = (std::filesystem::temp_directory_path() /
              ("eq_action_reader_" + std::to_string(::getpid()) + "_" + std::to_string(++count)))
                 .string();
    std::ofstream(m_path, std::ios::binary) << text;
  }
  ~TempFile() { std::filesystem::remove(m_path); }
  const std::string& path() const { return m_path; }

 private:
  std::string m_path;
};

std::vector<std::string> read_all(const std::string& text,
                                  std::vector<std::string>* where = nullptr) {
  TempFile file(text);
  DocumentReader reader(file.path(), "");
  std::vector<std::string> out;
  while (auto document = reader.next()) {
    out.push_back(document->dump());
    if (where) {
      where->push_back(reader.where().substr(reader.where().rfind('\'') + 1));
    }
  }
  return out;
}

TEST(ActionReader, ReadsOneDocumentOverManyLines) {
  std::vector<std::string> where;
  EXPECT_EQ(read_all("\n{\n  \"b\": [1,\n 2],\n  \"a\": 0\n}\n", &where),
            (std::vector<std::string>{R"({"b":[1,2],"a":0})"}));
  EXPECT_EQ(where, (std::vector<std::string>{""}));
  EXPECT_EQ(read_all("[1, 2]"), (std::vector<std::string>{"[1,2]"}));
}

TEST(ActionReader, ReadsJsonLines) {
  std::vector<std::string> where;
  EXPECT_EQ(read_all("{\"a\": 1}\n\n{\"a\": 2}\r\n  [3]\n", &where),
            (std::vector<std::string>{R"({"a":1})", R"({"a":2})", "[3]"}));
  EXPECT_EQ(where, (std::vector<std::string>{" line 1", " line 3", " line 4"}));
  EXPECT_TRUE(read_all("").empty());
  EXPECT_TRUE(read_all("\n  \n").empty());
}

TEST(ActionReader, NamesBadJson) {
  TempFile lines("{\"a\": 1}\n{\"a\": \n");
  EXPECT_NE(
      error_of([&] { read_all("{\"a\": 1}\n{\"a\": \n"); }).find("' line 2 is not valid JSON"),
      std::string::npos);
  const std::string truncated = error_of([&] { read_all("\n{\"a\": [1,\n2"); });
  EXPECT_NE(truncated.find("' is not valid JSON: parse error at line 3"), std::string::npos)
      << truncated;
  EXPECT_EQ(error_of([] { DocumentReader("/nonexistent/a.json", "the transform"); }),
            "cannot open the transform '/nonexistent/a.json': No such file or directory");
}

const char* const kRecord =
    R"({"group":"C4","element":1,"canvas":"square","fill":0,"input_size":[4,4],)"
    R"("canonical_size":[4,4],"exact":true,"to_canonical":[[0,1,0],[-1,0,3]],)"
    R"("from_canonical":[[0,-1,3],[1,0,0]]})";

TEST(ActionTransformList, OneRecordServesEveryAction) {
  TempFile file(kRecord);
  const TransformList list = TransformList::read(file.path());
  EXPECT_EQ(list.size(), 1u);
  EXPECT_EQ(list.for_action(7, "line 8").element, 1);
}

TEST(ActionTransformList, RecordsPerAction) {
  std::string text = std::string(kRecord) + "\n" + kRecord + "\n";
  text.replace(text.rfind("\"element\":1"), 11, "\"element\":3");
  TempFile file(text);
  const TransformList list = TransformList::read(file.path());
  EXPECT_EQ(list.size(), 2u);
  EXPECT_EQ(list.for_action(1, "x").element, 3);
  EXPECT_EQ(error_of([&] { list.for_action(2, "standard input line 3"); }),
            "standard input line 3 has no transform record: the transform '" + file.path() +
                "' holds 2 records, one per action");
}

TEST(ActionTransformList, NamesBadRecords) {
  std::string missing = kRecord;
  missing.replace(missing.find("\"canvas\":\"square\","), 18, "");
  TempFile no_canvas(std::string(kRecord) + "\n" + missing + "\n");
  EXPECT_EQ(
      error_of([&] { TransformList::read(no_canvas.path()); }),
      "the transform '" + no_canvas.path() + "' line 2: the transform record has no \"canvas\"");
  std::string bad_group = kRecord;
  bad_group.replace(bad_group.find("C4"), 2, "Q4");
  TempFile group(bad_group);
  EXPECT_NE(error_of([&] { TransformList::read(group.path()); }).find("unknown group 'Q4'"),
            std::string::npos);
  TempFile empty("\n");
  EXPECT_EQ(error_of([&] { TransformList::read(empty.path()); }),
            "the transform '" + empty.path() + "' holds no transform record");
}

}  // namespace
}  // namespace eq::action
