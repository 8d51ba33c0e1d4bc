#include "renderer/config.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>

#ifdef THIRDEYE_HAVE_TINYOBJLOADER
#include <tiny_obj_loader.h>
#endif

#include "io/param_config.h"
#include "io/rig_io.h"
#include "renderer/random.h"

namespace thirdeye::renderer {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d GetVec3(const io::ConfigMap& m, const std::string& key) {
  const auto v = m.GetDoubles(key, 3);
  return {v[0], v[1], v[2]};
}
Eigen::Vector3d GetVec3(const io::ConfigMap& m, const std::string& key,
                        const Eigen::Vector3d& def) {
  return m.Has(key) ? GetVec3(m, key) : def;
}

void Require(bool ok, const io::ConfigMap& m, const std::string& key, const std::string& what) {
  if (!ok) m.Fail(key, what);
}

Material ParseMaterial(const io::ConfigMap& m, const std::string& name, uint64_t seed) {
  Material mat;
  mat.name = name;
  const std::string type = m.GetString("type", "diffuse");
  if (type == "diffuse")
    mat.type = MaterialType::kDiffuse;
  else if (type == "glossy")
    mat.type = MaterialType::kGlossy;
  else if (type == "glass")
    mat.type = MaterialType::kGlass;
  else
    m.Fail("type", "unknown material type '" + type + "' (accepted: diffuse, glossy, glass)");
  Texture& t = mat.texture;
  const std::string pattern = m.GetString("pattern", "noise");
  if (!ParsePattern(pattern, &t.pattern))
    m.Fail("pattern", "unknown pattern '" + pattern +
                          "' (accepted: constant, noise, wood, brick, checker, poster)");
  t.color_a = ParseColor(m, "color", t.color_a);
  t.color_b = ParseColor(m, "color2", t.color_a * 0.5f);
  t.scale_m = m.GetDouble("scale_m", t.scale_m);
  t.octaves = static_cast<int>(m.GetInt("octaves", t.octaves));
  t.grain = m.GetDouble("grain", t.pattern == Pattern::kConstant ? 0.0 : t.grain);
  t.grain_scale_m = m.GetDouble("grain_scale_m", t.grain_scale_m);
  t.seed = static_cast<uint64_t>(
      m.GetInt("seed", static_cast<int64_t>(HashSeed(seed, HashString(name.c_str())) >> 2)));
  mat.specular = static_cast<float>(m.GetDouble(
      mat.type == MaterialType::kGlass ? "reflectance" : "specular",
      mat.type == MaterialType::kGlass ? 0.08 : (mat.type == MaterialType::kGlossy ? 0.2 : 0.0)));
  mat.roughness = static_cast<float>(m.GetDouble("roughness_rad", 0.0));
  Require(mat.specular >= 0 && mat.specular < 1, m, "specular", "must be in [0, 1)");
  Require(mat.roughness >= 0 && mat.roughness < 0.5, m, "roughness_rad", "must be in [0, 0.5)");
  mat.textureless = t.pattern == Pattern::kConstant;
  if (auto why = t.Check(); !why.empty()) m.Fail("", why);
  m.RejectUnknownKeys();
  return mat;
}

int MaterialRef(const Scene& scene, const io::ConfigMap& m, const std::string& key,
                const std::string& fallback = "") {
  const std::string name = fallback.empty() ? m.GetString(key) : m.GetString(key, fallback);
  const int id = scene.FindMaterial(name);
  if (id < 0) {
    std::string names;
    for (const auto& mat : scene.materials)
      if (mat.type != MaterialType::kEmitter) names += (names.empty() ? "" : ", ") + mat.name;
    m.Fail(key, "unknown material '" + name + "' (defined: " + names + ")");
  }
  return id;
}

void AddWall(Scene* scene, double x, double length, double height,
             const std::vector<RoomLayout::Opening>& holes, int material) {
  // Horizontal strips below and above the openings, piers between them.
  if (holes.empty()) {
    AddQuad(scene, {x, 0, 0}, {0, length, 0}, {0, 0, height}, material);
    return;
  }
  const double sill = holes.front().z0, top = holes.front().z1;
  AddQuad(scene, {x, 0, 0}, {0, length, 0}, {0, 0, sill}, material);
  AddQuad(scene, {x, 0, top}, {0, length, 0}, {0, 0, height - top}, material);
  double y = 0;
  for (const auto& h : holes) {
    if (h.y0 > y) AddQuad(scene, {x, y, sill}, {0, h.y0 - y, 0}, {0, 0, top - sill}, material);
    y = h.y1;
  }
  if (y < length) AddQuad(scene, {x, y, sill}, {0, length - y, 0}, {0, 0, top - sill}, material);
}

RoomLayout BuildRoom(Scene* scene, const io::ConfigMap& m) {
  RoomLayout room;
  room.width = m.GetDouble("width_m", room.width);
  room.length = m.GetDouble("length_m", room.length);
  room.height = m.GetDouble("height_m", room.height);
  Require(room.width > 0.5 && room.length > 0.5 && room.height > 1.0, m, "",
          "room needs width_m > 0.5, length_m > 0.5, height_m > 1");
  const int floor = MaterialRef(*scene, m, "floor");
  const int ceiling = MaterialRef(*scene, m, "ceiling");
  const int walls = MaterialRef(*scene, m, "walls");
  const int end_walls = m.Has("end_walls") ? MaterialRef(*scene, m, "end_walls") : walls;
  const double hw = 0.5 * room.width;
  AddQuad(scene, {-hw, 0, 0}, {room.width, 0, 0}, {0, room.length, 0}, floor);
  AddQuad(scene, {-hw, 0, room.height}, {room.width, 0, 0}, {0, room.length, 0}, ceiling);
  AddQuad(scene, {-hw, 0, 0}, {room.width, 0, 0}, {0, 0, room.height}, end_walls);
  AddQuad(scene, {-hw, room.length, 0}, {room.width, 0, 0}, {0, 0, room.height}, end_walls);

  std::vector<RoomLayout::Opening> left_holes, right_holes;
  if (auto w = m.GetOptionalMap("windows")) {
    const std::string wall = w->GetString("wall", "left");
    Require(wall == "left" || wall == "right" || wall == "both" || wall == "none", *w, "wall",
            "must be left, right, both or none");
    const double width = w->GetDouble("width_m", 1.4), spacing = w->GetDouble("spacing_m", 3.0);
    const double start = w->GetDouble("start_m", 1.0);
    const double sill = w->GetDouble("sill_m", 0.9), top = w->GetDouble("top_m", 2.2);
    Require(width > 0 && spacing >= width + 0.1, *w, "spacing_m", "must exceed width_m by 0.1 m");
    Require(sill >= 0 && top > sill && top < room.height, *w, "top_m",
            "needs 0 <= sill_m < top_m < room height");
    int glass = -1;
    if (w->Has("glass") && w->GetString("glass") != "none") {
      glass = MaterialRef(*scene, *w, "glass");
      Require(scene->materials[glass].type == MaterialType::kGlass, *w, "glass",
              "must name a material of type glass");
    }
    for (double y = start; y + width <= room.length - 0.2; y += spacing) {
      if (wall == "left" || wall == "both") left_holes.push_back({y, y + width, sill, top, true});
      if (wall == "right" || wall == "both")
        right_holes.push_back({y, y + width, sill, top, false});
    }
    for (const auto* holes : {&left_holes, &right_holes})
      for (const auto& h : *holes) {
        room.windows.push_back(h);
        if (glass >= 0) {
          const double x = h.left_wall ? -hw : hw;
          AddQuad(scene, {x, h.y0, h.z0}, {0, h.y1 - h.y0, 0}, {0, 0, h.z1 - h.z0}, glass);
        }
      }
    w->RejectUnknownKeys();
  }
  AddWall(scene, -hw, room.length, room.height, left_holes, walls);
  AddWall(scene, hw, room.length, room.height, right_holes, walls);

  if (auto d = m.GetOptionalMap("doors")) {
    const std::string wall = d->GetString("wall", "right");
    Require(wall == "left" || wall == "right" || wall == "both", *d, "wall",
            "must be left, right or both");
    const double width = d->GetDouble("width_m", 0.9), height = d->GetDouble("height_m", 2.05);
    const double spacing = d->GetDouble("spacing_m", 5.0), start = d->GetDouble("start_m", 2.0);
    Require(width > 0 && spacing > width && height > 0 && height < room.height, *d, "",
            "doors need 0 < width_m < spacing_m and 0 < height_m < room height");
    const int mat = MaterialRef(*scene, *d, "material");
    const double inset = 0.01;  // door leaves stand just proud of the wall
    for (double y = start; y + width <= room.length - 0.2; y += spacing) {
      if (wall == "left" || wall == "both")
        AddQuad(scene, {-hw + inset, y, 0}, {0, width, 0}, {0, 0, height}, mat);
      if (wall == "right" || wall == "both")
        AddQuad(scene, {hw - inset, y, 0}, {0, width, 0}, {0, 0, height}, mat);
    }
    d->RejectUnknownKeys();
  }
  m.RejectUnknownKeys();
  return room;
}

void LoadObj(Scene* scene, const io::ConfigMap& m, int material) {
#ifdef THIRDEYE_HAVE_TINYOBJLOADER
  std::string file = m.GetString("file");
  if (!std::filesystem::path(file).is_absolute() && !m.file().empty())
    file = (std::filesystem::path(m.file()).parent_path() / file).string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(file)) m.Fail("file", "cannot read OBJ mesh: " + reader.Error());
  const double scale = m.GetDouble("scale", 1.0);
  const double yaw = m.GetDouble("yaw_deg", 0.0) * kDeg;
  const Eigen::Vector3d pos = GetVec3(m, "position");
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto& attrib = reader.GetAttrib();
  Mesh mesh;
  mesh.material = material;
  for (size_t i = 0; i + 2 < attrib.vertices.size(); i += 3)
    mesh.vertices.push_back(pos + scale * r *
                                      Eigen::Vector3d(attrib.vertices[i], attrib.vertices[i + 1],
                                                      attrib.vertices[i + 2]));
  for (const auto& shape : reader.GetShapes()) {
    size_t offset = 0;
    for (const auto fv : shape.mesh.num_face_vertices) {
      for (size_t k = 1; k + 1 < fv; ++k)  // fan-triangulate polygons
        mesh.triangles.push_back({shape.mesh.indices[offset].vertex_index,
                                  shape.mesh.indices[offset + k].vertex_index,
                                  shape.mesh.indices[offset + k + 1].vertex_index});
      offset += fv;
    }
  }
  if (mesh.triangles.empty()) m.Fail("file", "OBJ mesh has no faces");
  scene->meshes.push_back(std::move(mesh));
#else
  m.Fail("file", "this build has no tinyobjloader; OBJ meshes are unavailable");
#endif
}

void AddObject(Scene* scene, const io::ConfigMap& m) {
  const std::string shape = m.GetString("shape");
  const int mat = MaterialRef(*scene, m, "material");
  if (shape == "box") {
    const Eigen::Vector3d size = GetVec3(m, "size_m");
    const Eigen::Vector3d base = GetVec3(m, "position");
    Require((size.array() > 0).all(), m, "size_m", "must be positive");
    AddBox(scene, base + Eigen::Vector3d(0, 0, 0.5 * size.z()), size,
           m.GetDouble("yaw_deg", 0) * kDeg, mat);
  } else if (shape == "cylinder") {
    const double r = m.GetDouble("radius_m"), h = m.GetDouble("height_m");
    Require(r > 0 && h > 0, m, "radius_m", "radius_m and height_m must be positive");
    AddCylinder(scene, GetVec3(m, "position"), r, h, static_cast<int>(m.GetInt("segments", 48)),
                mat);
  } else if (shape == "sphere") {
    Sphere s;
    s.center = GetVec3(m, "position");
    s.radius = m.GetDouble("radius_m");
    Require(s.radius > 0, m, "radius_m", "must be positive");
    s.material = mat;
    scene->spheres.push_back(s);
  } else if (shape == "plane") {
    AddQuad(scene, GetVec3(m, "corner"), GetVec3(m, "edge_u"), GetVec3(m, "edge_v"), mat);
  } else if (shape == "mesh") {
    LoadObj(scene, m, mat);
  } else {
    m.Fail("shape", "unknown shape '" + shape + "' (accepted: box, cylinder, sphere, plane, mesh)");
  }
  m.RejectUnknownKeys();
}

// Obstacles scattered from a seed; none inside the strip the camera travels.
void AddRandomObjects(Scene* scene, const io::ConfigMap& m, const RoomLayout& room, double path_y0,
                      double path_y1, uint64_t base_seed) {
  const int count = static_cast<int>(m.GetInt("count"));
  const uint64_t seed = static_cast<uint64_t>(m.GetInt("seed", static_cast<int64_t>(base_seed)));
  const auto yr = m.GetDoubles("y_range_m", 2);
  const auto sr = m.GetDoubles("size_range_m", 2);
  const double clear = m.GetDouble("clear_half_width_m", 0.35);
  const std::vector<std::string> shapes =
      m.Has("shapes") ? m.GetStrings("shapes")
                      : std::vector<std::string>{"box", "cylinder", "sphere"};
  const std::vector<std::string> mats = m.GetStrings("materials");
  Require(count >= 0 && count <= 500, m, "count", "must be in 0..500");
  Require(yr[0] < yr[1], m, "y_range_m", "must be [min, max] with min < max");
  Require(sr[0] > 0 && sr[0] <= sr[1], m, "size_range_m", "must be [min, max] with 0 < min <= max");
  Require(!mats.empty(), m, "materials", "needs at least one material");
  std::vector<int> mat_ids;
  for (const auto& name : mats) {
    const int id = scene->FindMaterial(name);
    if (id < 0) m.Fail("materials", "unknown material '" + name + "'");
    mat_ids.push_back(id);
  }
  for (const auto& s : shapes)
    Require(s == "box" || s == "cylinder" || s == "sphere", m, "shapes",
            "accepted shapes: box, cylinder, sphere");
  Pcg32 rng(seed, 17);
  const double hw = 0.5 * room.width;
  int placed = 0;
  for (int attempt = 0; placed < count && attempt < 50 * count + 50; ++attempt) {
    const std::string& shape = shapes[rng.Next() % shapes.size()];
    const int mat = mat_ids[rng.Next() % mat_ids.size()];
    const double size = sr[0] + (sr[1] - sr[0]) * rng.Uniform();
    const double height = shape == "sphere" ? size : size * (0.6 + 0.9 * rng.Uniform());
    const double y = yr[0] + (yr[1] - yr[0]) * rng.Uniform();
    const double x = (-hw + 0.5 * size + 0.02) + (room.width - size - 0.04) * rng.Uniform();
    const bool on_path = y + size > path_y0 - 0.5 && y - size < path_y1 + 0.8;
    if (on_path && std::abs(x) - 0.75 * size < clear) continue;
    if (y - size < 0 || y + size > room.length) continue;
    if (shape == "box") {
      AddBox(scene, {x, y, 0.5 * height}, {size, size * (0.5 + 0.5 * rng.Uniform()), height},
             rng.Uniform() * M_PI, mat);
    } else if (shape == "cylinder") {
      AddCylinder(scene, {x, y, 0}, 0.5 * size, height, 40, mat);
    } else {
      Sphere s;
      s.center = {x, y, 0.5 * size};
      s.radius = 0.5 * size;
      s.material = mat;
      scene->spheres.push_back(s);
    }
    ++placed;
  }
  m.RejectUnknownKeys();
}

CameraTiming ParseTiming(const io::ConfigMap& m, const CameraTiming& defaults) {
  CameraTiming t = defaults;
  io::ReadParams(m, CameraTimingParams(), &t);
  m.RejectUnknownKeys();
  return t;
}

}  // namespace

Rgb ParseColor(const io::ConfigMap& m, const std::string& key, const Rgb& fallback) {
  if (!m.Has(key)) return fallback;
  const auto v = m.GetDoubles(key, 3);
  for (double c : v)
    if (!(c >= 0 && c <= 1)) m.Fail(key, "colour components must be in [0, 1]");
  return Rgb(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

RigSpec ParseRigSpec(const io::ConfigMap& m) {
  RigSpec rig;
  io::ReadParams(m, RigParams(), &rig);
  if (!m.Has("focal_px")) rig.focal_px = 0.75 * rig.width;  // the default follows the width
  rig.third = rig.Left();
  Eigen::Vector3d position(0.5 * rig.baseline_m, -0.1, 0);  // above the pair's midpoint
  Eigen::Vector3d rot_deg = Eigen::Vector3d::Zero();
  if (auto t = m.GetOptionalMap("third")) {
    position = GetVec3(*t, "position_m", position);
    rot_deg = GetVec3(*t, "rotation_deg", rot_deg);
    rig.third.width = static_cast<int>(t->GetInt("width", rig.width));
    rig.third.height = static_cast<int>(t->GetInt("height", rig.height));
    rig.third.fx = rig.third.fy = t->GetDouble("focal_px", rig.focal_px);
    rig.third.cx = 0.5 * (rig.third.width - 1);
    rig.third.cy = 0.5 * (rig.third.height - 1);
    rig.third.model = core::ParseDistortionModel(t->GetString("distortion_model", "none"));
    if (rig.third.model != core::DistortionModel::kNone) {
      const int n = core::NumDistortionParams(rig.third.model);
      const auto d = t->GetDoubles("distortion", n);
      for (int i = 0; i < n; ++i) rig.third.distortion[i] = d[i];
    }
    t->RejectUnknownKeys();
  }
  // left_from_third: rotation Rx Ry Rz of the third camera's axes, centre at `position`.
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(rot_deg.x() * kDeg, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(rot_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rot_deg.z() * kDeg, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  rig.third_from_left = core::Rigid3d(r, position).Inverse();
  m.RejectUnknownKeys();
  return rig;
}

SensorOptions ParseSensorOptions(const io::ConfigMap& m, SensorOptions o) {
  io::ReadParams(m, SensorParams(), &o);
  m.RejectUnknownKeys();
  return o;
}

LightingSpec ParseLighting(const io::ConfigMap& m) {
  LightingSpec spec;
  m.GetString("type");  // required: a missing type fails naming the key
  io::ReadParams(m, LightingParams(), &spec);
  if (spec.type == LightingType::kDaylight) {
    // The time of day sets the sun's defaults, which the other keys override.
    DaylightLighting time;
    io::ReadParam(m, DaylightParams(), "time_of_day", &time);
    spec.daylight = DaylightDefaults(time.time_of_day);
    io::ReadParams(m, DaylightParams(), &spec.daylight, {"time_of_day"});
  } else {
    // So does the ballast of tubes their modulation; bulbs have none.
    LampLighting ballast;
    if (spec.type == LightingType::kFluorescent)
      io::ReadParam(m, LampParams(), "ballast", &ballast);
    LampLighting& lamps = spec.lamps;
    lamps = LampDefaults(spec.type, ballast.ballast);
    io::ReadParams(m, LampParams(), &lamps, {"ballast"});
    if (m.Has("phases_rad")) lamps.phases_rad = m.GetDoubles("phases_rad");
    if (m.Has("phosphor_lag_rad")) {
      const auto l = m.GetDoubles("phosphor_lag_rad", 3);
      lamps.phosphor_lag_rad = Eigen::Array3d(l[0], l[1], l[2]);
    }
    if (m.Has("x_m")) lamps.x_m = m.GetDoubles("x_m");
  }
  m.RejectUnknownKeys();
  return spec;
}

RenderConfig ParseRenderConfig(const io::ConfigMap& root) {
  RenderConfig c;
  c.source = root.file();
  if (root.Has("thirdeye_render") && root.GetInt("thirdeye_render") != 1)
    root.Fail("thirdeye_render", "unsupported version (expected 1)");
  c.seed = static_cast<uint64_t>(root.GetInt("seed", 1));
  c.rig = ParseRigSpec(root.GetMap("rig"));

  CameraTiming defaults;
  if (auto cams = root.GetOptionalMap("cameras")) {
    // Defaults for the three cameras; each camera's own map sets its offset.
    io::ReadParams(*cams, CameraTimingParams(), &defaults, {"shutter_offset_s"});
    auto timing = [&](const char* name) {
      auto sub = cams->GetOptionalMap(name);
      return sub ? ParseTiming(*sub, defaults) : defaults;
    };
    c.left = timing("left");
    c.right = timing("right");
    c.third = timing("third");
    cams->RejectUnknownKeys();
  }

  if (auto s = root.GetOptionalMap("sequence")) {
    io::ReadParams(*s, SequenceParams(), &c.sequence);
    if (s->Has("path")) {
      c.sequence.path.clear();
      for (const auto& w : s->GetMapList("path")) {
        Waypoint p;
        p.position = GetVec3(w, "position");
        p.yaw_deg = w.GetDouble("yaw_deg", 0.0);
        p.pitch_deg = w.GetDouble("pitch_deg", 0.0);
        w.RejectUnknownKeys();
        c.sequence.path.push_back(p);
      }
    }
    s->RejectUnknownKeys();
  }
  if (auto q = root.GetOptionalMap("quality")) {
    io::ReadParams(*q, IntegratorParams(), &c.integrator);
    q->RejectUnknownKeys();
  }
  if (auto s = root.GetOptionalMap("sensor")) c.sensor = ParseSensorOptions(*s);
  if (auto g = root.GetOptionalMap("ground_truth")) {
    io::ReadParams(*g, GroundTruthParams(), &c.ground_truth);
    g->RejectUnknownKeys();
  }

  // Scene: materials first (everything refers to them by name).
  const io::ConfigMap materials = root.GetMap("materials");
  for (const auto& name : materials.Keys())
    c.scene.AddMaterial(ParseMaterial(materials.GetMap(name), name, c.seed));
  materials.RejectUnknownKeys();
  const RoomLayout room = BuildRoom(&c.scene, root.GetMap("room"));
  if (root.Has("objects"))
    for (const auto& o : root.GetMapList("objects")) AddObject(&c.scene, o);
  if (auto r = root.GetOptionalMap("random_objects")) {
    double y0 = 1e9, y1 = -1e9;
    for (const auto& w : c.sequence.path) {
      y0 = std::min(y0, w.position.y());
      y1 = std::max(y1, w.position.y());
    }
    y1 = std::min(y1, y0 + c.sequence.speed_mps * c.sequence.frame_interval_s * c.sequence.frames);
    AddRandomObjects(&c.scene, *r, room, y0, y1, c.seed);
  }
  const io::ConfigMap lighting_map = root.GetMap("lighting");
  const LightingSpec lighting = ParseLighting(lighting_map);
  c.lighting_case = core::NameOf(LightingTypeNames(), lighting.type);
  try {
    BuildLighting(lighting, room, &c.scene);
  } catch (const core::InputError& e) {
    lighting_map.Fail(e.location().key, e.message());
  }
  root.RejectUnknownKeys();
  if (auto why = c.Check(); !why.empty()) throw core::InputError(why, root.Where());
  return c;
}

RenderConfig LoadRenderConfig(const std::string& path, const std::vector<std::string>& overrides) {
  return ParseRenderConfig(io::LoadConfigWithOverrides(path, overrides));
}

}  // namespace thirdeye::renderer
