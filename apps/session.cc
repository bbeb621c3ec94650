#include "session.h"

#include <limits>

namespace wayfind::apps {

Session::Session(const SessionOptions& o) : o_(o), stack_(o.stack) {}

bool Session::AddAttitude(double t, const sensors::ImuSample& s) {
  if (!o_.use_attitude) return false;
  if (s.rpy_rad) {
    fused_seen_ = true;
  } else if (fused_seen_) {
    return false;  // a raw accelerometer packet of a sensor that also gives its fused attitude
  }
  attitude_ = s;
  attitude_t_ = t;
  return true;
}

void Session::LoseAttitude() { attitude_.reset(); }

std::optional<sensors::ImuSample> Session::AttitudeFor(double t) const {
  if (!attitude_ || attitude_t_ > t + 1e-6 || t - attitude_t_ > o_.imu_max_age_s)
    return std::nullopt;
  return attitude_;
}

double Session::AttitudeAge(double t) const {
  return attitude_ ? t - attitude_t_ : std::numeric_limits<double>::infinity();
}

void Session::Advise(const feedback::WheelchairCommand& c) {
  out_.command = c;
  out_.command_changed = !said_any_ || c.stop != said_.stop ||
                         feedback::ReasonGist(c.reason) != feedback::ReasonGist(said_.reason);
  if (out_.command_changed) {
    said_ = c;
    said_any_ = true;
  }
}

const Session::Output& Session::Frame(double t, const sensors::RgbdFrame& f,
                                      double chair_speed_mps) {
  out_ = Output{};
  out_.report = &stack_.Process(f, AttitudeFor(t));
  if (o_.wheelchair) {
    Advise(advisor_.Update(t, *out_.report, chair_speed_mps));
  } else {
    out_.guide = guide_.Update(t, *out_.report);
  }
  return out_;
}

const Session::Output& Session::Tick(double t) {
  out_ = Output{};
  if (o_.wheelchair) {
    Advise(advisor_.Tick(t));
  } else {
    out_.guide = guide_.Tick(t);
  }
  return out_;
}

void FeedAttitude(const std::vector<sensors::ImuSample>& samples, sensors::TimestampNs frame_ns,
                  size_t& next, Session& session) {
  while (next < samples.size() && samples[next].stamp_ns <= frame_ns + 1000) {
    session.AddAttitude(samples[next].stamp_ns * 1e-9, samples[next]);
    ++next;
  }
}

}  // namespace wayfind::apps
