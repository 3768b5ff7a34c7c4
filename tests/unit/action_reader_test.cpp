#include "eq/action/document_reader.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <fcntl.h>
#include <sys/stat.h>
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

std::vector<std::string> read_all_documents(const std::string& text,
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
  EXPECT_EQ(read_all_documents("\n{\n  \"b\": [1,\n 2],\n  \"a\": 0\n}\n", &where),
            (std::vector<std::string>{R"({"b":[1,2],"a":0})"}));
  EXPECT_EQ(where, (std::vector<std::string>{""}));
  EXPECT_EQ(read_all_documents("[1, 2]"), (std::vector<std::string>{"[1,2]"}));
}

TEST(ActionReader, ReadsJsonLines) {
  std::vector<std::string> where;
  EXPECT_EQ(read_all_documents("{\"a\": 1}\n\n{\"a\": 2}\r\n  [3]\n", &where),
            (std::vector<std::string>{R"({"a":1})", R"({"a":2})", "[3]"}));
  EXPECT_EQ(where, (std::vector<std::string>{" line 1", " line 3", " line 4"}));
  EXPECT_TRUE(read_all_documents("").empty());
  EXPECT_TRUE(read_all_documents("\n  \n").empty());
}

TEST(ActionReader, NamesBadJson) {
  TempFile lines("{\"a\": 1}\n{\"a\": \n");
  EXPECT_NE(error_of([&] {
              read_all_documents("{\"a\": 1}\n{\"a\": \n");
            }).find("' line 2 is not valid JSON"),
            std::string::npos);
  const std::string truncated = error_of([&] { read_all_documents("\n{\"a\": [1,\n2"); });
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

// A FIFO in the temporary folder; the test writes records into it through a descriptor it
// keeps open (as eq-canon -t FIFO does), so the reader sees a live stream.
class RecordFifo {
 public:
  RecordFifo() {
    static int count = 0;
    m_path = (std::filesystem::temp_directory_path() /
              ("eq_record_fifo_" + std::to_string(::getpid()) + "_" + std::to_string(++count)))
                 .string();
    EXPECT_EQ(::mkfifo(m_path.c_str(), 0600), 0);
  }
  ~RecordFifo() {
    close_writer();
    std::filesystem::remove(m_path);
  }
  const std::string& path() const { return m_path; }
  void open_writer() { m_fd = ::open(m_path.c_str(), O_RDWR); }
  void send(const std::string& text) {
    ASSERT_EQ(::write(m_fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
  void close_writer() {
    if (m_fd >= 0)
      ::close(m_fd);
    m_fd = -1;
  }

 private:
  std::string m_path;
  int m_fd = -1;
};

std::string record_with_element(int element) {
  std::string text = kRecord;
  text.replace(text.find("\"element\":1"), 11, "\"element\":" + std::to_string(element));
  return text + "\n";
}

TEST(ActionTransformStream, ReadsOneRecordPerActionAsItArrives) {
  RecordFifo fifo;
  TransformStream stream(fifo.path(), true);  // opens without waiting for the writer
  fifo.open_writer();
  for (int n = 0; n < 3; ++n) {
    fifo.send(record_with_element(n));
    EXPECT_EQ(stream.for_action(n, "line " + std::to_string(n + 1)).element, n);
  }
  fifo.close_writer();
  stream.finish(3);
}

TEST(ActionTransformStream, AnActionBeforeItsRecordIsAnExtraLine) {
  RecordFifo fifo;
  TransformStream stream(fifo.path(), true);
  fifo.open_writer();
  fifo.send(record_with_element(0));
  EXPECT_EQ(stream.for_action(0, "line 1").element, 0);
  EXPECT_EQ(error_of([&] { stream.for_action(1, "standard input line 2"); }),
            "standard input line 2: an action came before frame 2 left eq-canon (the transform '" +
                fifo.path() +
                "' had no record for it when the action arrived): the policy printed more than "
                "one line for an earlier frame, or answered before reading its frame");
}

TEST(ActionTransformStream, AnActionWaitingBeforeItsRecordStaysAnExtraLineWhenTheRecordFollows) {
  // Two lines in one write: the second is there while the first is mapped, before record 2
  // exists. The record that then comes (the next frame, sent after the first answer left) does
  // not hide it.
  RecordFifo fifo;
  TransformStream stream(fifo.path(), true);
  fifo.open_writer();
  fifo.send(record_with_element(0));
  EXPECT_EQ(stream.for_action(0, "line 1").element, 0);
  stream.next_action_waiting(0);
  fifo.send(record_with_element(1));
  EXPECT_EQ(error_of([&] { stream.for_action(1, "standard input line 2"); }),
            "standard input line 2: an action came before frame 2 left eq-canon (the transform '" +
                fifo.path() +
                "' had no record for it when the action arrived): the policy printed more than "
                "one line for an earlier frame, or answered before reading its frame");
}

TEST(ActionTransformStream, AnActionWaitingAfterItsRecordIsTheNextAnswer) {
  RecordFifo fifo;
  TransformStream stream(fifo.path(), true);
  fifo.open_writer();
  fifo.send(record_with_element(0) + record_with_element(1));
  EXPECT_EQ(stream.for_action(0, "line 1").element, 0);
  stream.next_action_waiting(0);  // record 2 is there: a batch, where frames run ahead
  EXPECT_EQ(stream.for_action(1, "line 2").element, 1);
  fifo.close_writer();
  stream.finish(2);
}

TEST(ActionTransformStream, StreamsOutOfStepNameTheFrame) {
  {  // the records end first
    RecordFifo fifo;
    TransformStream stream(fifo.path(), false);
    fifo.open_writer();
    fifo.send(record_with_element(0));
    fifo.close_writer();
    stream.for_action(0, "line 1");
    EXPECT_EQ(error_of([&] { stream.for_action(1, "line 2"); }),
              "line 2: frame 2 has no transform record: the transform '" + fifo.path() +
                  "' ended after 1 records (the policy printed more lines than it was sent "
                  "frames)");
  }
  {  // a record left over: a frame with no action
    RecordFifo fifo;
    TransformStream stream(fifo.path(), false);
    fifo.open_writer();
    fifo.send(record_with_element(0) + record_with_element(1));
    fifo.close_writer();
    stream.for_action(0, "line 1");
    EXPECT_EQ(error_of([&] { stream.finish(1); }),
              "frame 2 got no action: the transform '" + fifo.path() +
                  "' has its transform record, but the actions ended after 1 (the policy "
                  "printed no line for a frame, or stopped)");
  }
  {  // a writer that never came: no records, no hang
    RecordFifo fifo;
    TransformStream stream(fifo.path(), false);
    stream.finish(0);
  }
}

}  // namespace
}  // namespace eq::action
