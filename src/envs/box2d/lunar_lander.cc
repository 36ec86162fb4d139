#include "vild/envs/box2d/lunar_lander.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vild {

namespace {

// gym 0.10.5 lunar_lander.py constants (environments.md §4.1).
constexpr double kFps = 50.0;
constexpr double kScale = 30.0;
constexpr double kMainEnginePower = 13.0;
constexpr double kSideEnginePower = 0.6;
constexpr double kInitialRandom = 1000.0;
constexpr double kLegAway = 20.0;
constexpr double kLegDown = 18.0;
constexpr double kLegW = 2.0;
constexpr double kLegH = 8.0;
constexpr double kLegSpringTorque = 40.0;
constexpr double kSideEngineHeight = 14.0;
constexpr double kSideEngineAway = 12.0;
constexpr double kViewportW = 600.0;
constexpr double kViewportH = 400.0;
constexpr int kChunks = 11;
constexpr int kVelocityIterations = 6 * 30;
constexpr int kPositionIterations = 2 * 30;
constexpr double kW = kViewportW / kScale;  // 20 m
constexpr double kH = kViewportH / kScale;  // 13.333 m
constexpr double kHelipadY = kH / 4.0;
constexpr double kLanderPoly[6][2] = {{-14, 17}, {-17, 0}, {-17, -10}, {17, -10}, {17, 0}, {14, 17}};

constexpr uint16_t kGroundCategory = 0x0001;
constexpr uint16_t kLanderCategory = 0x0010;
constexpr uint16_t kLegCategory = 0x0020;

constexpr const char* kEnvId = "LunarLanderContinuous-v2";
constexpr size_t kRngWords = std::tuple_size<Rng::State>::value;
constexpr size_t kHeaderSize = 2 * kRngWords + 1;  // RNG state as 32-bit halves, then the step count

double Shaping(const double* s) {
  return -100.0 * std::sqrt(s[0] * s[0] + s[1] * s[1]) - 100.0 * std::sqrt(s[2] * s[2] + s[3] * s[3]) -
         100.0 * std::abs(s[4]) + 10.0 * s[6] + 10.0 * s[7];
}

std::string LengthError(size_t got, size_t want, const char* detail) {
  std::ostringstream msg;
  msg << kEnvId << ": physics state has length " << got << ", expected " << want << " (" << detail << ")";
  return msg.str();
}

}  // namespace

std::array<double, 2> LunarLanderHeuristic(const double* s, const LunarLanderHeuristicGains& gains) {
  // gym's heuristic(env, s), continuous branch (environments.md §4.4).
  const double angle_targ = std::clamp(s[0] * 0.5 + s[2] * 1.0, -0.4, 0.4);  // point towards the centre
  const double hover_targ = 0.55 * std::abs(s[0]);
  double angle_todo = (angle_targ - s[4]) * gains.angle_p - s[5] * gains.angle_d;
  double hover_todo = (hover_targ - s[1]) * gains.hover_p - s[3] * gains.hover_d;
  if (s[6] != 0.0 || s[7] != 0.0) {  // a leg is down: stop steering, only damp the vertical speed
    angle_todo = 0.0;
    hover_todo = -s[3] * gains.hover_d;
  }
  return {std::clamp(hover_todo * 20.0 - 1.0, -1.0, 1.0), std::clamp(-angle_todo * 20.0, -1.0, 1.0)};
}

// The Box2D world and the episode's bookkeeping. The struct is its own contact listener (§4.2 step 6).
struct LunarLander::World : public b2ContactListener {
  World() : world(b2Vec2(0.0f, -10.0f)) {}  // pybox2d defaults: gravity (0, -10), sleeping allowed

  void BeginContact(b2Contact* contact) override {
    const b2Body* a = contact->GetFixtureA()->GetBody();
    const b2Body* b = contact->GetFixtureB()->GetBody();
    if (a == lander || b == lander) game_over = true;
    for (int k = 0; k < 2; ++k) {
      if (a == legs[k] || b == legs[k]) ground_contact[k] = true;
    }
  }

  void EndContact(b2Contact* contact) override {
    const b2Body* a = contact->GetFixtureA()->GetBody();
    const b2Body* b = contact->GetFixtureB()->GetBody();
    for (int k = 0; k < 2; ++k) {
      if (a == legs[k] || b == legs[k]) ground_contact[k] = false;
    }
  }

  // Like gym's _destroy(): the listener is detached first so that destroying touching contacts is silent.
  void DestroyBodies() {
    world.SetContactListener(nullptr);
    for (b2Body** body : {&moon, &lander, &legs[0], &legs[1]}) {
      if (*body != nullptr) world.DestroyBody(*body);
      *body = nullptr;
    }
  }

  b2World world;
  b2Body* moon = nullptr;
  b2Body* lander = nullptr;
  b2Body* legs[2] = {nullptr, nullptr};  // legs[0] is i = -1 (on the +x side), legs[1] is i = +1
  bool game_over = false;
  bool ground_contact[2] = {false, false};
  bool has_prev_shaping = false;
  double prev_shaping = 0.0;

  // Replay log for Get/SetPhysicsState.
  Rng::State reset_rng_state{};
  std::vector<double> actions;  // 2 clipped values per agent step
};

EnvSpec LunarLander::MakeSpec() {
  const double inf = std::numeric_limits<double>::infinity();
  EnvSpec spec;
  spec.id = kEnvId;
  spec.observation_space = Box::Uniform(8, -inf, inf);
  spec.action_space = Box::Uniform(2, -1.0, 1.0);
  spec.max_episode_steps = 1000;
  spec.dt = 1.0 / kFps;
  spec.reward_threshold = 200.0;
  spec.physics = "box2d 2.4.1 (gym 0.10.5 lunar_lander.py, s1 / (W/2))";
  return spec;
}

LunarLander::LunarLander() : Env(MakeSpec()), world_(std::make_unique<World>()) {
  // gym's constructor already calls reset(); a copy of the RNG keeps the env's own stream untouched, and
  // GetState is then valid before the first Reset.
  Rng local;
  local.set_state(rng().state());
  double obs[8];
  Build(local, obs);
}

LunarLander::~LunarLander() = default;

void LunarLander::Build(Rng& rng, double* obs) {
  World& w = *world_;
  w.DestroyBodies();
  w.reset_rng_state = rng.state();
  w.actions.clear();
  w.actions.reserve(2 * 1000);
  w.game_over = false;
  w.ground_contact[0] = w.ground_contact[1] = false;
  w.has_prev_shaping = false;
  w.prev_shaping = 0.0;
  ending_ = Ending::kNone;

  // Terrain (§4.2 step 1): 12 heights, the helipad flattened, smoothed with a wrap-around at i = 0.
  double height[kChunks + 1];
  for (double& h : height) h = rng.Uniform(0.0, kH / 2.0);
  double chunk_x[kChunks];
  for (int i = 0; i < kChunks; ++i) chunk_x[i] = kW / (kChunks - 1) * i;
  for (int i = kChunks / 2 - 2; i <= kChunks / 2 + 2; ++i) height[i] = kHelipadY;
  double smooth_y[kChunks];
  for (int i = 0; i < kChunks; ++i) {
    const double prev = height[i == 0 ? kChunks : i - 1];  // Python's height[-1] is the 12th height
    smooth_y[i] = 0.33 * (prev + height[i] + height[i + 1]);
  }

  // Moon (§4.2 step 2): a bottom edge with default fixture values, then the 10 terrain edges.
  b2BodyDef moon_def;
  w.moon = w.world.CreateBody(&moon_def);
  {
    b2EdgeShape edge;
    edge.SetTwoSided(b2Vec2(0.0f, 0.0f), b2Vec2(static_cast<float>(kW), 0.0f));
    b2FixtureDef fd;
    fd.shape = &edge;
    w.moon->CreateFixture(&fd);
  }
  for (int i = 0; i < kChunks - 1; ++i) {
    b2EdgeShape edge;
    edge.SetTwoSided(b2Vec2(static_cast<float>(chunk_x[i]), static_cast<float>(smooth_y[i])),
                     b2Vec2(static_cast<float>(chunk_x[i + 1]), static_cast<float>(smooth_y[i + 1])));
    b2FixtureDef fd;
    fd.shape = &edge;
    fd.density = 0.0f;
    fd.friction = 0.1f;
    w.moon->CreateFixture(&fd);
  }

  // Lander (§4.2 step 3).
  const double initial_y = kH;
  b2BodyDef lander_def;
  lander_def.type = b2_dynamicBody;
  lander_def.position.Set(static_cast<float>(kW / 2.0), static_cast<float>(initial_y));
  lander_def.angle = 0.0f;
  w.lander = w.world.CreateBody(&lander_def);
  {
    b2Vec2 vertices[6];
    for (int k = 0; k < 6; ++k) {
      vertices[k].Set(static_cast<float>(kLanderPoly[k][0] / kScale),
                      static_cast<float>(kLanderPoly[k][1] / kScale));
    }
    b2PolygonShape poly;
    poly.Set(vertices, 6);
    b2FixtureDef fd;
    fd.shape = &poly;
    fd.density = 5.0f;
    fd.friction = 0.1f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = kLanderCategory;
    fd.filter.maskBits = kGroundCategory;
    w.lander->CreateFixture(&fd);
  }
  // §4.2 step 4: x is drawn before y.
  const double force_x = rng.Uniform(-kInitialRandom, kInitialRandom);
  const double force_y = rng.Uniform(-kInitialRandom, kInitialRandom);
  w.lander->ApplyForceToCenter(b2Vec2(static_cast<float>(force_x), static_cast<float>(force_y)), true);

  // Legs (§4.2 step 5): i = -1 then +1.
  for (int k = 0; k < 2; ++k) {
    const double i = k == 0 ? -1.0 : 1.0;
    b2BodyDef leg_def;
    leg_def.type = b2_dynamicBody;
    leg_def.position.Set(static_cast<float>(kW / 2.0 - i * kLegAway / kScale), static_cast<float>(initial_y));
    leg_def.angle = static_cast<float>(i * 0.05);
    b2Body* leg = w.world.CreateBody(&leg_def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
    b2FixtureDef fd;
    fd.shape = &box;
    fd.density = 1.0f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = kLegCategory;
    fd.filter.maskBits = kGroundCategory;
    leg->CreateFixture(&fd);

    b2RevoluteJointDef rjd;
    rjd.bodyA = w.lander;
    rjd.bodyB = leg;
    rjd.localAnchorA.Set(0.0f, 0.0f);
    rjd.localAnchorB.Set(static_cast<float>(i * kLegAway / kScale), static_cast<float>(kLegDown / kScale));
    // pybox2d sets referenceAngle = bodyB.angle - bodyA.angle; Box2D 2.4.1's C++ default is 0 (§4.2 step 5).
    rjd.referenceAngle = leg->GetAngle() - w.lander->GetAngle();
    rjd.enableMotor = true;
    rjd.enableLimit = true;
    rjd.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    rjd.motorSpeed = static_cast<float>(0.3 * i);
    if (k == 0) {
      rjd.lowerAngle = static_cast<float>(0.9 - 0.5);
      rjd.upperAngle = 0.9f;
    } else {
      rjd.lowerAngle = -0.9f;
      rjd.upperAngle = static_cast<float>(-0.9 + 0.5);
    }
    w.world.CreateJoint(&rjd);
    w.legs[k] = leg;
  }
  w.world.SetContactListener(&w);

  // §4.2 step 7: reset() returns the observation of step([0, 0]), which also draws two dispersion values.
  const double zero[2] = {0.0, 0.0};
  Advance(rng, zero, obs);
}

StepResult LunarLander::Advance(Rng& rng, const double* a, double* obs) {
  World& w = *world_;
  b2Body* lander = w.lander;

  // tip and side come from the angle before the impulses (§4.3).
  const double angle = lander->GetAngle();
  const double tip[2] = {std::sin(angle), std::cos(angle)};
  const double side[2] = {-tip[1], tip[0]};
  const double dispersion[2] = {rng.Uniform(-1.0, 1.0) / kScale, rng.Uniform(-1.0, 1.0) / kScale};

  double m_power = 0.0;
  if (a[0] > 0.0) {
    m_power = (std::clamp(a[0], 0.0, 1.0) + 1.0) * 0.5;
    const double ox = tip[0] * (4.0 / kScale + 2.0 * dispersion[0]) + side[0] * dispersion[1];
    const double oy = -tip[1] * (4.0 / kScale + 2.0 * dispersion[0]) - side[1] * dispersion[1];
    const b2Vec2 pos = lander->GetPosition();
    const b2Vec2 point(static_cast<float>(pos.x + ox), static_cast<float>(pos.y + oy));
    // The particle gym creates here collides only with the ground, so it is omitted (§4.3).
    lander->ApplyLinearImpulse(b2Vec2(static_cast<float>(-ox * kMainEnginePower * m_power),
                                      static_cast<float>(-oy * kMainEnginePower * m_power)),
                               point, true);
  }

  double s_power = 0.0;
  if (std::abs(a[1]) > 0.5) {
    const double direction = a[1] > 0.0 ? 1.0 : -1.0;
    s_power = std::clamp(std::abs(a[1]), 0.5, 1.0);
    const double ox =
        tip[0] * dispersion[0] + side[0] * (3.0 * dispersion[1] + direction * kSideEngineAway / kScale);
    const double oy =
        -tip[1] * dispersion[0] - side[1] * (3.0 * dispersion[1] + direction * kSideEngineAway / kScale);
    const b2Vec2 pos = lander->GetPosition();
    const b2Vec2 point(static_cast<float>(pos.x + ox - tip[0] * 17.0 / kScale),
                       static_cast<float>(pos.y + oy + tip[1] * kSideEngineHeight / kScale));
    lander->ApplyLinearImpulse(b2Vec2(static_cast<float>(-ox * kSideEnginePower * s_power),
                                      static_cast<float>(-oy * kSideEnginePower * s_power)),
                               point, true);
  }

  w.world.Step(static_cast<float>(1.0 / kFps), kVelocityIterations, kPositionIterations);

  // Observation from the body origin and the centre-of-mass velocity, in float64 (§4.3).
  const b2Vec2 pos = lander->GetPosition();
  const b2Vec2 vel = lander->GetLinearVelocity();
  obs[0] = (pos.x - kW / 2.0) / (kW / 2.0);
  obs[1] = (pos.y - (kHelipadY + kLegDown / kScale)) / (kW / 2.0);  // gym 0.10.5 divides by W/2, not H/2
  obs[2] = vel.x * (kW / 2.0) / kFps;
  obs[3] = vel.y * (kH / 2.0) / kFps;
  obs[4] = lander->GetAngle();
  obs[5] = 20.0 * lander->GetAngularVelocity() / kFps;
  obs[6] = w.ground_contact[0] ? 1.0 : 0.0;
  obs[7] = w.ground_contact[1] ? 1.0 : 0.0;

  StepResult result;
  const double shaping = Shaping(obs);
  if (w.has_prev_shaping) result.reward = shaping - w.prev_shaping;
  w.prev_shaping = shaping;
  w.has_prev_shaping = true;
  result.reward -= m_power * 0.30;
  result.reward -= s_power * 0.03;

  // Termination order of §4.3: a crash or leaving the screen gives -100, then sleeping overrides with +100.
  ending_ = Ending::kNone;
  if (w.game_over || std::abs(obs[0]) >= 1.0) {
    result.terminated = true;
    result.reward = -100.0;
    ending_ = w.game_over ? Ending::kCrash : Ending::kOutOfScreen;
  }
  if (!lander->IsAwake()) {
    result.terminated = true;
    result.reward = 100.0;
    ending_ = Ending::kLanded;
  }
  return result;
}

void LunarLander::ResetImpl(Rng& rng, double* obs) { Build(rng, obs); }

StepResult LunarLander::StepImpl(const double* action, double* obs) {
  // Out-of-range actions are clipped (gym >= 0.10.6 behaviour; gym 0.10.5 asserted instead, §4.3).
  const double a[2] = {std::clamp(action[0], -1.0, 1.0), std::clamp(action[1], -1.0, 1.0)};
  world_->actions.push_back(a[0]);
  world_->actions.push_back(a[1]);
  return Advance(rng(), a, obs);
}

std::vector<double> LunarLander::GetPhysicsState() const {
  // Layout: [lo32(w0), hi32(w0), ..., lo32(w3), hi32(w3), n_steps, a0_0, a1_0, ..., a0_{n-1}, a1_{n-1}],
  // with w the env RNG's state at the start of the last reset. 32-bit halves are exact in a double.
  const World& w = *world_;
  std::vector<double> physics;
  physics.reserve(kHeaderSize + w.actions.size());
  for (uint64_t word : w.reset_rng_state) {
    physics.push_back(static_cast<double>(word & 0xFFFFFFFFULL));
    physics.push_back(static_cast<double>(word >> 32));
  }
  physics.push_back(static_cast<double>(w.actions.size() / 2));
  physics.insert(physics.end(), w.actions.begin(), w.actions.end());
  return physics;
}

void LunarLander::SetPhysicsState(const std::vector<double>& physics) {
  if (physics.size() < kHeaderSize) {
    throw std::invalid_argument(
        LengthError(physics.size(), kHeaderSize, "at least 8 RNG half-words and the step count"));
  }
  Rng::State state{};
  for (size_t k = 0; k < kRngWords; ++k) {
    const double lo = physics[2 * k];
    const double hi = physics[2 * k + 1];
    for (double half : {lo, hi}) {
      if (!(half >= 0.0 && half <= 4294967295.0 && half == std::floor(half))) {
        throw std::invalid_argument(std::string(kEnvId) + ": physics state RNG entry " +
                                    std::to_string(half) + " is not a 32-bit unsigned integer");
      }
    }
    state[k] = static_cast<uint64_t>(lo) | (static_cast<uint64_t>(hi) << 32);
  }
  const double n = physics[2 * kRngWords];
  if (!(n >= 0.0 && n <= 1e9 && n == std::floor(n))) {
    throw std::invalid_argument(std::string(kEnvId) + ": physics state step count " + std::to_string(n) +
                                " is not a non-negative integer");
  }
  const size_t steps = static_cast<size_t>(n);
  const size_t expected = kHeaderSize + 2 * steps;
  if (physics.size() != expected) {
    throw std::invalid_argument(LengthError(physics.size(), expected, "9 + 2 x step count"));
  }
  for (size_t j = kHeaderSize; j < expected; ++j) {
    if (!std::isfinite(physics[j])) {
      throw std::invalid_argument(std::string(kEnvId) + ": physics state action entry " +
                                  std::to_string(j - kHeaderSize) + " is not finite");
    }
  }

  // Box2D's caches cannot be written back: rebuild the episode by rerunning the reset and its actions.
  Rng local;
  local.set_state(state);
  double obs[8];
  Build(local, obs);
  for (size_t t = 0; t < steps; ++t) {
    const double a[2] = {std::clamp(physics[kHeaderSize + 2 * t], -1.0, 1.0),
                         std::clamp(physics[kHeaderSize + 2 * t + 1], -1.0, 1.0)};
    world_->actions.push_back(a[0]);
    world_->actions.push_back(a[1]);
    Advance(local, a, obs);
  }
}

}  // namespace vild
