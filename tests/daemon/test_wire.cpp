// daemon/wire: the schedule states that say another daemon owns the platform.
#include "daemon/wire.hpp"

#include <catch2/catch.hpp>

#include <stewart/schedule_status_t.hpp>

using stewart::schedule_status_t;

TEST_CASE("drivesPlatform: every state of an active schedule, also waiting for CONTINUE or the measurement", "[daemon][wire]") {
  schedule_status_t m{};
  const std::int8_t driving[] = {schedule_status_t::STATE_REQUEST, schedule_status_t::STATE_MOVING,
                                 schedule_status_t::STATE_SETTLING, schedule_status_t::STATE_CAPTURING,
                                 schedule_status_t::STATE_WAITING_CONFIRM,
                                 schedule_status_t::STATE_WAITING_MEASUREMENT};
  const std::int8_t not_driving[] = {schedule_status_t::STATE_IDLE, schedule_status_t::STATE_IDENTIFYING,
                                     schedule_status_t::STATE_DONE, schedule_status_t::STATE_FAULT,
                                     schedule_status_t::STATE_ABORTED};
  for (const std::int8_t s : driving) {
    m.state = s;
    m.passive = false;
    CHECK(stewart::daemon::drivesPlatform(m));
    m.passive = true;  // a passive daemon (replay, --passive) never drives
    CHECK_FALSE(stewart::daemon::drivesPlatform(m));
  }
  m.passive = false;
  for (const std::int8_t s : not_driving) {
    m.state = s;
    CHECK_FALSE(stewart::daemon::drivesPlatform(m));
  }
}

TEST_CASE("wireState maps WAITING_MEASUREMENT to its own schedule_status_t state", "[daemon][wire]") {
  CHECK(stewart::daemon::wireState(stewart::daemon::ScheduleState::WaitingMeasurement) ==
        schedule_status_t::STATE_WAITING_MEASUREMENT);
  CHECK(stewart::daemon::wireState(stewart::daemon::ScheduleState::WaitingConfirm) ==
        schedule_status_t::STATE_WAITING_CONFIRM);
}
