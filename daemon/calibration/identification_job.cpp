#include "daemon/calibration/identification_job.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <exception>
#include <string>
#include <utility>

namespace stewart::daemon {

IdentificationJob::IdentificationJob(bool synchronous, std::function<void(const char*)> fault_injector)
    : synchronous_(synchronous), fault_injector_(std::move(fault_injector)) {}

void IdentificationJob::join() {
  if (thread_.joinable()) thread_.join();
}

void IdentificationJob::start(const Geometry& current, std::vector<CapturedSample> samples,
                              const CalibrationOptions& o, Post post) {
  join();
  auto job = [this, current, o, post = std::move(post), samples = std::move(samples)]() mutable {
    const auto t0 = std::chrono::steady_clock::now();
    IdentificationOutcome out;
    try {  // never std::terminate from this thread: a failure is a result that is not accepted
      if (fault_injector_) fault_injector_("identification");
      out.result = runCalibration(current, samples, o);
    } catch (const std::exception& e) {
      out.result = CalibrationResult{};
      out.result.reason = std::string("identification failed with an internal error: ") + e.what() +
                          " — the samples are in the journal; report this, then IDENTIFY_NOW or --resume";
      spdlog::error("{}", out.result.reason);
    }
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.samples = std::move(samples);
    post(std::move(out));
  };
  if (synchronous_) job();
  else thread_ = std::thread(std::move(job));
}

}  // namespace stewart::daemon
