#include "tabletop.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

namespace sim {

namespace {

constexpr double kTravelZ = 0.10;  // the gripper's height between moves
constexpr double kTimestep = 0.004;

const char* const kBlockRgba[kBlocks] = {"0.85 0.16 0.12 1", "0.14 0.30 0.86 1"};
const char* const kPadRgba[kBlocks] = {"0.96 0.66 0.60 1", "0.62 0.74 0.96 1"};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// One box of an L as an MJCF geom, scaled by `scale`, `half_z` tall (half) centred at `z`.
std::string box_geom(const Box& box, double scale, double half_z, double z,
                     const std::string& attributes) {
  return "<geom type=\"box\" size=\"" + fmt(box.hx * scale) + " " + fmt(box.hy * scale) + " " +
         fmt(half_z) + "\" pos=\"" + fmt(box.cx * scale) + " " + fmt(box.cy * scale) + " " +
         fmt(z) + "\" " + attributes + "/>";
}

std::string model_xml(int size) {
  const double fovy = 2 * std::atan(kViewSide / 2 / kCameraZ) * 180 / kPi;
  std::string xml =
      "<mujoco model=\"tabletop\">"
      "<compiler angle=\"radian\"/>"
      "<option timestep=\"" +
      fmt(kTimestep) +
      "\"/>"
      // znear and zfar are fractions of the extent: 1 m and 10 m, around the camera's 6 m.
      "<statistic extent=\"10\" center=\"0 0 0\"/>"
      "<visual>"
      "<quality offsamples=\"0\" shadowsize=\"0\"/>"
      "<map znear=\"0.1\" zfar=\"1\"/>"
      "<global offwidth=\"" +
      std::to_string(size) + "\" offheight=\"" + std::to_string(size) +
      "\"/>"
      // Ambient light only: every face shows its own colour, the same at every turn about the
      // vertical, so a turned scene gives a turned picture.
      "<headlight ambient=\"1 1 1\" diffuse=\"0 0 0\" specular=\"0 0 0\"/>"
      "</visual>"
      "<default><geom density=\"500\" friction=\"0.8 0.005 0.0001\"/></default>"
      "<worldbody>"
      "<geom name=\"table\" type=\"box\" size=\"0.5 0.5 0.02\" pos=\"0 0 -0.02\" "
      "rgba=\"0.50 0.47 0.43 1\"/>"
      "<camera name=\"overhead\" pos=\"0 0 " +
      fmt(kCameraZ) +
      "\" xyaxes=\"1 0 0 0 1 0\" "
      "fovy=\"" +
      fmt(fovy) + "\"/>";
  for (int i = 0; i < kBlocks; ++i) {
    const std::string attributes =
        "contype=\"0\" conaffinity=\"0\" rgba=\"" + std::string(kPadRgba[i]) + "\"";
    xml += "<body name=\"pad" + std::to_string(i) + "\" mocap=\"true\" pos=\"0 0 0\">";
    for (const Box& box : {kArm, kFoot})
      xml += box_geom(box, kPadScale, kPadHeight / 2, kPadHeight / 2, attributes);
    xml += "</body>";
  }
  for (int i = 0; i < kBlocks; ++i) {
    const std::string attributes = "rgba=\"" + std::string(kBlockRgba[i]) + "\"";
    xml += "<body name=\"block" + std::to_string(i) + "\" pos=\"0 0 " + fmt(kBlockHalfHeight) +
           "\"><joint type=\"free\"/>";
    for (const Box& box : {kArm, kFoot})
      xml += box_geom(box, 1.0, kBlockHalfHeight, 0, attributes);
    xml += "</body>";
  }
  xml +=
      "<body name=\"gripper\" mocap=\"true\" pos=\"0 0 0.3\">"
      "<geom type=\"cylinder\" size=\"0.008 0.02\" pos=\"0 0 0.02\" group=\"3\" contype=\"0\" "
      "conaffinity=\"0\" rgba=\"0.2 0.2 0.2 1\"/></body>"
      "</worldbody><equality>";
  for (int i = 0; i < kBlocks; ++i)
    xml += "<weld name=\"grip" + std::to_string(i) + "\" body1=\"gripper\" body2=\"block" +
           std::to_string(i) + "\" active=\"false\" solref=\"0.01 1\"/>";
  xml += "</equality></mujoco>";
  return xml;
}

double smoothstep(double s) {
  return s * s * (3 - 2 * s);
}

void yaw_quat(double yaw, mjtNum q[4]) {
  q[0] = std::cos(yaw / 2);
  q[1] = 0;
  q[2] = 0;
  q[3] = std::sin(yaw / 2);
}

double quat_yaw(const mjtNum* q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

int require_id(const mjModel* m, int type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0)
    throw std::runtime_error("the tabletop model has no '" + name + "'");
  return id;
}

}  // namespace

Tabletop::Tabletop(int size) : m_size(size) {
  const std::string xml = model_xml(size);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "tabletop.xml", static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("cannot make MuJoCo's virtual file for the model");
  std::memcpy(vfs->filedata[vfs->nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  m_model = mj_loadXML("tabletop.xml", vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m_model)
    throw std::runtime_error(std::string("MuJoCo cannot load the model: ") + error);
  m_data = mj_makeData(m_model);
  m_camera = require_id(m_model, mjOBJ_CAMERA, "overhead");
  m_gripper_mocap = m_model->body_mocapid[require_id(m_model, mjOBJ_BODY, "gripper")];
  for (int i = 0; i < kBlocks; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::string n = std::to_string(i);
    m_block_body[k] = require_id(m_model, mjOBJ_BODY, "block" + n);
    const int joint = m_model->body_jntadr[m_block_body[k]];
    m_block_qpos[k] = m_model->jnt_qposadr[joint];
    m_block_dof[k] = m_model->jnt_dofadr[joint];
    m_pad_mocap[k] = m_model->body_mocapid[require_id(m_model, mjOBJ_BODY, "pad" + n)];
    m_weld[k] = require_id(m_model, mjOBJ_EQUALITY, "grip" + n);
  }
  m_focal = size * kCameraZ / kViewSide;
}

Tabletop::~Tabletop() {
  delete m_renderer;
  if (m_data)
    mj_deleteData(m_data);
  if (m_model)
    mj_deleteModel(m_model);
}

std::array<double, 2> Tabletop::pixel_to_world(double px, double py, double z) const {
  const double c = (m_size - 1) / 2.0, distance = kCameraZ - z;
  return {(px - c) * distance / m_focal, -(py - c) * distance / m_focal};
}

std::array<double, 2> Tabletop::world_to_pixel(double x, double y, double z) const {
  const double c = (m_size - 1) / 2.0, distance = kCameraZ - z;
  return {c + m_focal * x / distance, c - m_focal * y / distance};
}

void Tabletop::reset(const Scene& scene) {
  mj_resetData(m_model, m_data);
  for (int i = 0; i < kBlocks; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Pose b = scene.block(i), p = scene.pad(i);
    mjtNum* q = m_data->qpos + m_block_qpos[k];
    q[0] = b.x;
    q[1] = b.y;
    q[2] = kBlockHalfHeight + 0.0002;
    yaw_quat(b.yaw, q + 3);
    mjtNum* pos = m_data->mocap_pos + 3 * m_pad_mocap[k];
    pos[0] = p.x;
    pos[1] = p.y;
    pos[2] = 0;
    yaw_quat(p.yaw, m_data->mocap_quat + 4 * m_pad_mocap[k]);
    m_model->eq_active[m_weld[k]] = 0;
    m_pads[k] = p;
  }
  mjtNum* g = m_data->mocap_pos + 3 * m_gripper_mocap;
  g[0] = 0;
  g[1] = 0;
  g[2] = 0.3;
  m_gripper_yaw = 0;
  yaw_quat(0, m_data->mocap_quat + 4 * m_gripper_mocap);
  mj_forward(m_model, m_data);
  step(static_cast<int>(0.1 / kTimestep));
}

void Tabletop::step(int count) {
  for (int k = 0; k < count; ++k)
    mj_step(m_model, m_data);
}

void Tabletop::move_gripper(double x, double y, double z, double yaw, double seconds) {
  mjtNum* pos = m_data->mocap_pos + 3 * m_gripper_mocap;
  const double from[3] = {pos[0], pos[1], pos[2]}, to[3] = {x, y, z};
  const double yaw0 = m_gripper_yaw;
  const int steps = std::max(1, static_cast<int>(std::ceil(seconds / kTimestep)));
  for (int k = 1; k <= steps; ++k) {
    const double s = smoothstep(static_cast<double>(k) / steps);
    for (int a = 0; a < 3; ++a)
      pos[a] = from[a] + s * (to[a] - from[a]);
    yaw_quat(yaw0 + s * (yaw - yaw0), m_data->mocap_quat + 4 * m_gripper_mocap);
    mj_step(m_model, m_data);
  }
  m_gripper_yaw = yaw;
}

double Tabletop::surface_below(double x, double y, int& geom) const {
  const mjtNum from[3] = {x, y, 0.5}, down[3] = {0, 0, -1};
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 0, 1, 1};  // not the gripper's group 3
  geom = -1;
  const mjtNum distance = mj_ray(m_model, m_data, from, down, groups, 1, -1, &geom);
  if (distance < 0 || geom < 0)
    return 0.0;  // off the table's edge: as if at table height
  return 0.5 - distance;
}

Pose Tabletop::block_pose(int i) const {
  const int body = m_block_body[static_cast<std::size_t>(i)];
  return {m_data->xpos[3 * body], m_data->xpos[3 * body + 1], quat_yaw(m_data->xquat + 4 * body)};
}

void Tabletop::settle(double max_seconds) {
  const int chunk = static_cast<int>(0.02 / kTimestep);
  for (double t = 0; t < max_seconds; t += chunk * kTimestep) {
    step(chunk);
    double fastest = 0;
    for (int i = 0; i < kBlocks; ++i)
      for (int a = 0; a < 6; ++a)
        fastest =
            std::max(fastest, std::abs(m_data->qvel[m_block_dof[static_cast<std::size_t>(i)] + a]));
    if (fastest < 0.005)
      return;
  }
}

ActionResult Tabletop::execute(const Action& action) {
  const double start = m_data->time;
  ActionResult result;
  const auto pick = pixel_to_world(action.pick_x, action.pick_y, kPickHeight);
  const auto place = pixel_to_world(action.place_x, action.place_y, kPickHeight);
  const mjtNum* g = m_data->mocap_pos + 3 * m_gripper_mocap;

  auto travel = [&](double x, double y) {
    return std::max(0.15, std::hypot(x - g[0], y - g[1]) / 0.5);
  };
  move_gripper(pick[0], pick[1], kTravelZ, 0, travel(pick[0], pick[1]));
  int geom = -1;
  const double top = surface_below(pick[0], pick[1], geom);
  move_gripper(pick[0], pick[1], top + 0.001, 0, 0.3);
  mj_forward(m_model, m_data);
  int held = -1;
  double hold_offset = 0;  // gripper height above the held block's bottom
  if (geom >= 0) {
    const int body = m_model->geom_bodyid[geom];
    for (int i = 0; i < kBlocks; ++i)
      if (m_block_body[static_cast<std::size_t>(i)] == body && g[2] - top <= kGripReach)
        held = i;
  }
  if (held >= 0) {
    const auto k = static_cast<std::size_t>(held);
    const int gripper_body = m_model->eq_obj1id[m_weld[k]];
    const int block_body = m_model->eq_obj2id[m_weld[k]];
    // MuJoCo 2.2.2 keeps the weld's relative pose from compile time: write the current one
    // (data[3..5] = R1^T (x2 - x1), data[6..9] = conj(q1) q2) before switching it on.
    mjtNum* data = m_model->eq_data + mjNEQDATA * m_weld[k];
    mjtNum delta[3], conj[4];
    for (int a = 0; a < 3; ++a) {
      data[a] = 0;
      delta[a] = m_data->xpos[3 * block_body + a] - m_data->xpos[3 * gripper_body + a];
    }
    mju_rotVecMatT(data + 3, delta, m_data->xmat + 9 * gripper_body);
    mju_negQuat(conj, m_data->xquat + 4 * gripper_body);
    mju_mulQuat(data + 6, conj, m_data->xquat + 4 * block_body);
    m_model->eq_active[m_weld[k]] = 1;
    hold_offset = g[2] - (m_data->xpos[3 * block_body + 2] - kBlockHalfHeight);
  }
  result.gripped = held;
  move_gripper(pick[0], pick[1], kTravelZ, 0, 0.3);
  const double carry = std::max(
      {0.3, std::hypot(place[0] - pick[0], place[1] - pick[1]) / 0.4, std::abs(action.yaw) / 2.5});
  move_gripper(place[0], place[1], kTravelZ, action.yaw, carry);
  const double lowest = held >= 0 ? hold_offset + 0.002 : 2 * kBlockHalfHeight + 0.005;
  move_gripper(place[0], place[1], lowest, action.yaw, 0.35);
  if (held >= 0)
    m_model->eq_active[m_weld[static_cast<std::size_t>(held)]] = 0;
  step(static_cast<int>(0.05 / kTimestep));
  move_gripper(place[0], place[1], kTravelZ, action.yaw, 0.2);
  settle(1.0);
  result.sim_seconds = m_data->time - start;
  return result;
}

std::array<BlockState, kBlocks> Tabletop::blocks() const {
  std::array<BlockState, kBlocks> out;
  for (int i = 0; i < kBlocks; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Pose b = block_pose(i);
    const mjtNum* r = m_data->xmat + 9 * m_block_body[k];
    BlockState& s = out[k];
    s.distance = std::hypot(b.x - m_pads[k].x, b.y - m_pads[k].y);
    s.yaw_error = wrap_angle(b.yaw - m_pads[k].yaw);
    s.tilt = std::acos(std::clamp(r[8], -1.0, 1.0));
    s.z = m_data->xpos[3 * m_block_body[k] + 2];
    s.placed = s.distance <= kSuccessDistance && std::abs(s.yaw_error) <= kSuccessYaw &&
               s.tilt <= kSuccessYaw && s.z < kBlockHalfHeight + 0.005;
  }
  return out;
}

bool Tabletop::success() const {
  for (const BlockState& s : blocks())
    if (!s.placed)
      return false;
  return true;
}

bool Tabletop::expert_action(Action& action) const {
  const auto state = blocks();
  for (int i = 0; i < kBlocks; ++i) {
    if (state[static_cast<std::size_t>(i)].placed)
      continue;
    const Pose b = block_pose(i), p = m_pads[static_cast<std::size_t>(i)];
    const auto pick = world_to_pixel(b.x, b.y, kPickHeight);
    const auto place = world_to_pixel(p.x, p.y, kPickHeight);
    action = {pick[0], pick[1], place[0], place[1], wrap_angle(p.yaw - b.yaw)};
    return true;
  }
  return false;
}

std::vector<std::uint8_t> Tabletop::observe() {
  if (!m_renderer)
    m_renderer = new Renderer(m_model, m_size, m_size);
  mj_forward(m_model, m_data);
  const Frame frame = m_renderer->render(m_data, m_camera, kCameraZ);
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(m_size * m_size * 4));
  for (std::size_t p = 0; p < frame.height_m.size(); ++p) {
    for (std::size_t c = 0; c < 3; ++c)
      rgba[4 * p + c] = frame.rgb[3 * p + c];
    const double units = std::round(frame.height_m[p] / kHeightUnit);
    rgba[4 * p + 3] = static_cast<std::uint8_t>(std::clamp(units, 0.0, 255.0));
  }
  return rgba;
}

}  // namespace sim
