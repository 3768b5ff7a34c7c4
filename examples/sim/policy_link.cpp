#include "policy_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "eq/error.hpp"

namespace sim {

namespace {

using Clock = std::chrono::steady_clock;

// eq-canon | policy. Arguments: N, eq-canon's N options, then the policy's argv; paths come in
// the environment, so that nothing is spliced into the script's text. The pipeline runs in the
// background with the script's stdin given to eq-canon explicitly (a background command's
// default stdin is /dev/null), then the shell closes its own ends: the policy alone holds the
// answers' stream, so its death ends the stream at once.
constexpr const char* kFrontScript =
    "n=$1; shift; canon=(\"${@:1:$n}\"); shift \"$n\"\n"
    "exec 3<&0\n"
    "\"$EQ_SIM_CANON\" \"${canon[@]}\" -o png -t \"$EQ_SIM_RECORDS\" <&3 3<&- | \"$@\" 3<&- &\n"
    "exec 3<&- 0<&- 1>&-\n"
    "wait $!\n";

void make_fifo(const std::string& path) {
  ::unlink(path.c_str());
  if (::mkfifo(path.c_str(), 0600) != 0)
    throw eq::Error("cannot make the FIFO " + eq::quote(path) + ": " + std::strerror(errno));
}

double seconds_left(Clock::time_point deadline) {
  return std::chrono::duration<double>(deadline - Clock::now()).count();
}

}  // namespace

PolicyLink::PolicyLink(LinkOptions options) : m_options(std::move(options)) {}

PolicyLink::~PolicyLink() {
  stop();
}

void PolicyLink::stop() {
  m_process.reset();  // kills the process groups
  m_uncanon.reset();
  for (int* fd : {&m_records_in, &m_records_out})
    if (*fd >= 0) {
      ::close(*fd);
      *fd = -1;
    }
  m_records_pending.clear();
}

void PolicyLink::start() {
  eq::process::StreamOptions options;
  options.timeout_seconds = m_options.timeout_seconds;
  if (!wrapped()) {
    m_process =
        std::make_unique<eq::process::StreamProcess>(m_options.command, options, "the policy");
    ++m_starts;
    return;
  }
  const std::string rec1 = m_options.fifo_dir + "/records-in",
                    rec2 = m_options.fifo_dir + "/records-out";
  make_fifo(rec1);
  make_fifo(rec2);
  // Our read end first (a non-blocking open), so that eq-canon's open for writing finds it.
  m_records_in = ::open(rec1.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (m_records_in < 0)
    throw eq::Error("cannot open the FIFO " + eq::quote(rec1) + ": " + std::strerror(errno));
  eq::process::StreamOptions front = options;
  front.environment = {"EQ_SIM_CANON=" + m_options.eq_canon, "EQ_SIM_RECORDS=" + rec1};
  std::vector<std::string> argv = {"bash", "-c", kFrontScript, "bash",
                                   std::to_string(m_options.canon->size())};
  argv.insert(argv.end(), m_options.canon->begin(), m_options.canon->end());
  argv.insert(argv.end(), m_options.command.begin(), m_options.command.end());
  m_process =
      std::make_unique<eq::process::StreamProcess>(argv, front, "the policy behind eq-canon");
  m_uncanon = std::make_unique<eq::process::StreamProcess>(
      std::vector<std::string>{m_options.eq_uncanon, "-t", rec2, "-s", m_options.schema}, options,
      "eq-uncanon");
  ++m_starts;
  // eq-uncanon opens its record FIFO when it starts; ours opens once it has (ENXIO before).
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(m_options.timeout_seconds));
  while ((m_records_out = ::open(rec2.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC)) < 0) {
    if (errno != ENXIO || seconds_left(deadline) <= 0) {
      const int error = errno;
      stop();
      throw eq::Error("eq-uncanon did not open its record FIFO within " +
                      std::to_string(m_options.timeout_seconds) + " s (" + std::strerror(error) +
                      ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::fcntl(m_records_out, F_SETFL, O_WRONLY);  // blocking writes from now on
}

std::string PolicyLink::read_record(const std::string& context) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(m_options.timeout_seconds));
  for (;;) {
    const auto end = m_records_pending.find('\n');
    if (end != std::string::npos) {
      std::string line = m_records_pending.substr(0, end);
      m_records_pending.erase(0, end + 1);
      return line;
    }
    const double left = seconds_left(deadline);
    if (left <= 0)
      throw eq::Error(context + ": eq-canon wrote no transform record within " +
                      std::to_string(m_options.timeout_seconds) + " s");
    pollfd p{m_records_in, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left * 1000) + 1) < 0 && errno != EINTR)
      throw eq::Error(context + ": poll: " + std::strerror(errno));
    char buf[65536];
    const ssize_t got = ::read(m_records_in, buf, sizeof buf);
    if (got > 0) {
      m_records_pending.append(buf, static_cast<std::size_t>(got));
    } else if (got == 0 && (p.revents & POLLHUP)) {
      throw eq::Error(context + ": eq-canon closed its record stream");
    } else if (got < 0 && errno != EAGAIN && errno != EINTR) {
      throw eq::Error(context + ": reading eq-canon's records: " + std::strerror(errno));
    }
  }
}

Exchange PolicyLink::step(const std::string& frame, const std::string& context) {
  if (!m_process)
    start();
  Exchange out;
  try {
    // StreamProcess names the exchange in its messages: the frame's number in this start.
    out.answer = m_process->exchange(frame, "frame " + std::to_string(m_process->exchanges() + 1));
    if (wrapped())
      out.record = read_record(context);
  } catch (const eq::Error&) {
    stop();
    throw;
  }
  return out;
}

std::string PolicyLink::map_back(const Exchange& exchange, const std::string& context) {
  try {
    const std::string line = exchange.record + "\n";
    std::size_t written = 0;
    while (written < line.size()) {
      const ssize_t n = ::write(m_records_out, line.data() + written, line.size() - written);
      if (n < 0 && errno == EINTR)
        continue;
      if (n <= 0)
        throw eq::Error(context +
                        ": cannot pass the record to eq-uncanon: " + std::strerror(errno));
      written += static_cast<std::size_t>(n);
    }
    return m_uncanon->exchange(exchange.answer + "\n",
                               "action " + std::to_string(m_uncanon->exchanges() + 1));
  } catch (const eq::Error&) {
    stop();
    throw;
  }
}

void PolicyLink::drop(const Exchange&) {
  if (wrapped())
    stop();
}

void PolicyLink::finish() {
  if (!m_process)
    return;
  try {
    m_process->finish();
    if (m_uncanon) {
      ::close(m_records_out);
      m_records_out = -1;
      m_uncanon->finish();
    }
  } catch (const eq::Error&) {
    stop();
    throw;
  }
  stop();
}

}  // namespace sim
