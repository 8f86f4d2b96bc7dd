#include "daemon/calibration/journal.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <fstream>
#include <unistd.h>

namespace stewart::daemon {

namespace {

nlohmann::json headerJson(const JournalHeader& h) {
  return {{"journal", "stewart-calib samples"}, {"version", 1}, {"session", h.session}, {"platform", h.platform},
          {"poses", h.poses}};
}

template <int N>
std::vector<double> vec(const Eigen::Matrix<double, N, 1>& v) {
  return std::vector<double>(v.data(), v.data() + N);
}

std::string writeAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return std::strerror(errno);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return std::strerror(errno);
  return {};
}

/// A skip line, or false (then it may be a sample line).
bool skipFromJsonLine(const std::string& line, SkipRecord& k) {
  try {
    const auto j = nlohmann::json::parse(line);
    if (!j.is_object() || !j.value("skipped", false)) return false;
    k.index = j.at("index").get<int>();
    k.utime = j.at("utime").get<std::int64_t>();
    k.reason = j.value("reason", "");
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

std::string sampleToJsonLine(const CapturedSample& s) {
  std::vector<double> cov(s.pose.covariance.data(), s.pose.covariance.data() + 36);
  const nlohmann::json j{{"index", s.index},
                         {"validation", s.validation},
                         {"utime", s.utime},
                         {"q_mm", vec<6>(s.q)},
                         {"t_mm", vec<3>(s.pose.mean.t)},
                         {"angles_rad", vec<3>(s.pose.mean.angles)},
                         {"covariance", cov},
                         {"used", s.pose.used},
                         {"rejected", s.pose.rejected}};
  return j.dump() + "\n";
}

bool sampleFromJsonLine(const std::string& line, CapturedSample& s, std::string& why) {
  try {
    const auto j = nlohmann::json::parse(line);
    s.index = j.at("index").get<int>();
    s.validation = j.at("validation").get<bool>();
    s.utime = j.at("utime").get<std::int64_t>();
    const auto q = j.at("q_mm").get<std::vector<double>>();
    const auto t = j.at("t_mm").get<std::vector<double>>();
    const auto a = j.at("angles_rad").get<std::vector<double>>();
    const auto c = j.at("covariance").get<std::vector<double>>();
    if (q.size() != 6 || t.size() != 3 || a.size() != 3 || c.size() != 36) {
      why = "wrong vector sizes";
      return false;
    }
    for (int i = 0; i < 6; ++i) s.q[i] = q[i];
    s.pose.mean.t = Vec3(t[0], t[1], t[2]);
    s.pose.mean.angles = Vec3(a[0], a[1], a[2]);
    for (int k = 0; k < 36; ++k) s.pose.covariance.data()[k] = c[k];
    s.pose.used = j.at("used").get<int>();
    s.pose.rejected = j.at("rejected").get<int>();
    s.pose.ok = true;
    if (!s.q.allFinite() || !s.pose.mean.allFinite() || !s.pose.covariance.allFinite()) {
      why = "non-finite values";
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    why = e.what();
    return false;
  }
}

std::string Journal::open(const std::string& path, const JournalHeader& header, std::vector<CapturedSample>& loaded,
                          std::vector<std::string>& warnings, std::vector<SkipRecord>* skipped) {
  close();
  path_ = path;
  loaded.clear();
  if (skipped) skipped->clear();
  std::string text;
  bool exists = false;
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      exists = true;
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  }
  std::size_t good_end = 0;  // bytes up to the end of the last good line
  bool torn = false;
  if (exists && !text.empty()) {
    std::size_t pos = 0;
    int lineno = 0;
    while (pos < text.size()) {
      const std::size_t nl = text.find('\n', pos);
      const bool complete = nl != std::string::npos;
      const std::string line = text.substr(pos, complete ? nl - pos : std::string::npos);
      const std::size_t next = complete ? nl + 1 : text.size();
      ++lineno;
      if (lineno == 1) {
        nlohmann::json h;
        try {
          h = nlohmann::json::parse(line);
        } catch (const std::exception&) {
          return path + ":1: not a stewart-calib journal (unreadable header); move it away to start a new session";
        }
        if (h.value("journal", "") != "stewart-calib samples")
          return path + ":1: not a stewart-calib journal; move it away to start a new session";
        if (h.value("session", "") != header.session || h.value("platform", "") != header.platform)
          return path + ":1: journal of another session (schedule or platform differ: '" + h.value("session", "") +
                 "' / '" + h.value("platform", "") + "'); use another session directory or move the journal away";
      } else if (!line.empty()) {
        CapturedSample s;
        SkipRecord k;
        std::string why;
        if (complete && skipFromJsonLine(line, k)) {
          if (skipped) skipped->push_back(k);
        } else if (complete && sampleFromJsonLine(line, s, why)) {
          loaded.push_back(s);
        } else if (next == text.size()) {
          warnings.push_back(path + ":" + std::to_string(lineno) + ": torn last line dropped" +
                             (why.empty() ? "" : " (" + why + ")"));
          torn = true;
          break;
        } else {
          return path + ":" + std::to_string(lineno) + ": corrupt journal line (" + why +
                 "); repair or move the journal away";
        }
      }
      good_end = next;
      pos = next;
    }
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) return "cannot open journal " + path + ": " + std::strerror(errno);
  if (torn && ::ftruncate(fd_, static_cast<off_t>(good_end)) != 0)
    return "cannot drop the torn last line of " + path + ": " + std::strerror(errno);
  if (!exists || text.empty()) {
    const std::string err = writeAll(fd_, headerJson(header).dump() + "\n");
    if (!err.empty()) return "cannot write journal " + path + ": " + err;
  }
  return {};
}

std::string Journal::append(const CapturedSample& s) { return enqueue(sampleToJsonLine(s)); }

std::string Journal::appendSkip(const SkipRecord& k) {
  const nlohmann::json j{{"skipped", true}, {"index", k.index}, {"utime", k.utime}, {"reason", k.reason}};
  return enqueue(j.dump() + "\n");
}

std::string Journal::enqueue(std::string line) {
  if (fd_ < 0) return "journal is not open";
  pending_.push_back(std::move(line));
  return flush();
}

std::string Journal::flush() {
  while (!pending_.empty()) {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) return "cannot append to journal " + path_ + ": " + std::strerror(errno);
    const std::string err = writeAll(fd_, pending_.front());
    if (!err.empty()) {
      // Cut a partly written line off again: the file ends on a whole line, and the line stays queued.
      if (::ftruncate(fd_, st.st_size) != 0) {
        // The next successful write still starts after the torn bytes; open() drops a torn line only
        // at the end, so say so — this needs a person.
        return "cannot append to journal " + path_ + ": " + err + ", and cutting the torn line off failed too (" +
               std::strerror(errno) + ")";
      }
      return "cannot append to journal " + path_ + ": " + err + " (" + std::to_string(pending_.size()) +
             " entr" + (pending_.size() == 1 ? "y" : "ies") + " kept in memory, written when the disk has room)";
    }
    pending_.pop_front();
  }
  return {};
}

void Journal::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace stewart::daemon
