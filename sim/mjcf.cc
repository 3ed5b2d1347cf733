#include "sim/mjcf.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace mjbench::sim {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.12g", v);
  return buf;
}

template <class It>
std::string Nums(It begin, It end) {
  std::string out;
  for (It it = begin; it != end; ++it) {
    if (!out.empty()) out += ' ';
    out += Num(*it);
  }
  return out;
}

std::string V3(const Vec3& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }
std::string Q(const Quat& q) {
  Quat n = q.normalized();
  return Num(n.w()) + " " + Num(n.x()) + " " + Num(n.y()) + " " + Num(n.z());
}
template <size_t N>
std::string A(const std::array<double, N>& a) {
  return Nums(a.begin(), a.end());
}

std::string Attr(const char* key, const std::string& value) { return std::string(" ") + key + "=\"" + value + "\""; }

const char* GeomTypeName(GeomType t) {
  switch (t) {
    case GeomType::kPlane:
      return "plane";
    case GeomType::kSphere:
      return "sphere";
    case GeomType::kCapsule:
      return "capsule";
    case GeomType::kEllipsoid:
      return "ellipsoid";
    case GeomType::kCylinder:
      return "cylinder";
    case GeomType::kBox:
      return "box";
    case GeomType::kMesh:
      return "mesh";
  }
  return "box";
}

const char* JointTypeName(JointType t) {
  switch (t) {
    case JointType::kFree:
      return "free";
    case JointType::kBall:
      return "ball";
    case JointType::kSlide:
      return "slide";
    case JointType::kHinge:
      return "hinge";
  }
  return "hinge";
}

bool IsIdentity(const Quat& q) { return q.w() == 1.0 && q.x() == 0 && q.y() == 0 && q.z() == 0; }

void WriteGeom(std::ostringstream& os, const Geom& g, const std::string& indent) {
  os << indent << "<geom" << (g.name.empty() ? "" : Attr("name", g.name)) << Attr("type", GeomTypeName(g.type));
  if (g.type == GeomType::kMesh) {
    os << Attr("mesh", g.mesh);
  } else {
    os << Attr("size", V3(g.size));
  }
  os << Attr("pos", V3(g.pos));
  if (!IsIdentity(g.quat)) os << Attr("quat", Q(g.quat));
  if (!g.material.empty()) {
    os << Attr("material", g.material);
  } else {
    os << Attr("rgba", A(g.rgba));
  }
  os << Attr("group", std::to_string(g.group)) << Attr("contype", std::to_string(g.contype))
     << Attr("conaffinity", std::to_string(g.conaffinity)) << Attr("condim", std::to_string(g.condim))
     << Attr("friction", V3(g.friction));
  if (g.mass) {
    os << Attr("mass", Num(*g.mass));
  } else {
    os << Attr("density", Num(g.density));
  }
  if (!g.solref.empty()) os << Attr("solref", g.solref);
  if (!g.solimp.empty()) os << Attr("solimp", g.solimp);
  if (g.priority != 0) os << Attr("priority", std::to_string(g.priority));
  os << "/>\n";
}

void WriteBody(std::ostringstream& os, const Body& b, const std::string& indent, bool is_world) {
  const std::string in = indent + "  ";
  if (!is_world) {
    os << indent << "<body" << Attr("name", b.name) << Attr("pos", V3(b.pos));
    if (!IsIdentity(b.quat)) os << Attr("quat", Q(b.quat));
    os << ">\n";
    if (b.inertial) {
      const Inertial& i = *b.inertial;
      os << in << "<inertial" << Attr("pos", V3(i.pos)) << Attr("mass", Num(i.mass))
         << Attr("fullinertia", A(i.inertia)) << "/>\n";
    }
  }
  for (const Joint& j : b.joints) {
    if (j.type == JointType::kFree) {
      os << in << "<freejoint" << (j.name.empty() ? "" : Attr("name", j.name)) << "/>\n";
      continue;
    }
    os << in << "<joint" << Attr("name", j.name) << Attr("type", JointTypeName(j.type)) << Attr("pos", V3(j.pos))
       << Attr("axis", V3(j.axis));
    if (j.range) {
      os << Attr("limited", "true") << Attr("range", A(*j.range));
    } else {
      os << Attr("limited", "false");
    }
    os << Attr("damping", Num(j.damping)) << Attr("armature", Num(j.armature)) << Attr("stiffness", Num(j.stiffness))
       << Attr("frictionloss", Num(j.frictionloss)) << Attr("ref", Num(j.ref)) << Attr("springref", Num(j.springref))
       << "/>\n";
  }
  for (const Geom& g : b.geoms) WriteGeom(os, g, in);
  for (const Site& s : b.sites) {
    os << in << "<site" << Attr("name", s.name) << Attr("type", GeomTypeName(s.type)) << Attr("pos", V3(s.pos))
       << Attr("size", V3(s.size)) << Attr("rgba", A(s.rgba)) << Attr("group", std::to_string(s.group));
    if (!IsIdentity(s.quat)) os << Attr("quat", Q(s.quat));
    os << "/>\n";
  }
  for (const Camera& c : b.cameras) {
    os << in << "<camera" << Attr("name", c.name) << Attr("mode", "fixed") << Attr("pos", V3(c.pos))
       << Attr("quat", Q(c.quat)) << Attr("fovy", Num(c.fovy_deg)) << "/>\n";
  }
  for (const Body& child : b.children) WriteBody(os, child, in, false);
  if (!is_world) os << indent << "</body>\n";
}

void AppendU32(std::string& out, uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); }
void AppendF32(std::string& out, float v) { out.append(reinterpret_cast<const char*>(&v), 4); }

}  // namespace

std::string MjcfDocument::MeshToStl(const Mesh& mesh) {
  if (mesh.faces.size() % 3 != 0 || mesh.vertices.size() % 3 != 0) {
    throw std::invalid_argument("mesh '" + mesh.name + "': vertex and face arrays must hold triples");
  }
  const size_t nv = mesh.vertices.size() / 3;
  std::string out(80, '\0');
  std::memcpy(out.data(), "mjbench generated mesh", 22);
  AppendU32(out, static_cast<uint32_t>(mesh.faces.size() / 3));
  for (size_t f = 0; f < mesh.faces.size(); f += 3) {
    for (int k = 0; k < 3; ++k) AppendF32(out, 0.0f);  // normal: MuJoCo recomputes it
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces[f + k];
      if (v < 0 || static_cast<size_t>(v) >= nv) {
        throw std::invalid_argument("mesh '" + mesh.name + "': face index " + std::to_string(v) + " outside [0, " +
                                    std::to_string(nv) + ")");
      }
      for (int c = 0; c < 3; ++c) AppendF32(out, mesh.vertices[3 * v + c]);
    }
    out.append(2, '\0');
  }
  return out;
}

std::string MjcfDocument::ToXml() const {
  std::ostringstream os;
  const ModelOptions& o = options;
  os << "<mujoco" << Attr("model", model_name) << ">\n";
  os << "  <compiler angle=\"radian\" autolimits=\"false\" inertiafromgeom=\"auto\"/>\n";
  os << "  <option" << Attr("timestep", Num(o.timestep)) << Attr("integrator", o.integrator) << Attr("cone", o.cone)
     << Attr("iterations", std::to_string(o.iterations)) << Attr("gravity", V3(o.gravity)) << "/>\n";
  // Constraint memory is allocated per mjData (MuJoCo 2.2 has no dynamic arena): enough rows for
  // a cluttered task, small enough that a world is cheap to create. stack_cups' three cups of
  // eighteen boards filled 800 rows once while a placement was being tried (clang's numerics).
  os << "  <size njmax=\"2000\" nconmax=\"500\"/>\n";
  os << "  <statistic" << Attr("extent", Num(o.extent)) << Attr("center", V3(o.center)) << "/>\n";
  os << "  <visual>\n"
     << "    <global" << Attr("offwidth", std::to_string(o.offscreen_width))
     << Attr("offheight", std::to_string(o.offscreen_height)) << "/>\n"
     << "    <quality" << Attr("shadowsize", std::to_string(o.shadowsize))
     << Attr("offsamples", std::to_string(o.offsamples)) << Attr("numslices", std::to_string(o.numslices))
     << Attr("numstacks", std::to_string(o.numstacks)) << Attr("numquads", std::to_string(o.numquads)) << "/>\n"
     << "    <map" << Attr("znear", Num(o.znear / o.extent)) << Attr("zfar", Num(o.zfar / o.extent)) << "/>\n"
     << "    <headlight" << Attr("ambient", A(o.headlight_ambient)) << Attr("diffuse", A(o.headlight_diffuse))
     << " specular=\"0 0 0\"/>\n"
     << "  </visual>\n";
  os << "  <asset>\n";
  for (const Texture& t : textures) {
    os << "    <texture" << Attr("name", t.name) << Attr("type", t.type) << Attr("builtin", t.builtin)
       << Attr("rgb1", A(t.rgb1)) << Attr("rgb2", A(t.rgb2)) << Attr("width", std::to_string(t.width))
       << Attr("height", std::to_string(t.height)) << "/>\n";
  }
  for (const Material& m : materials) {
    os << "    <material" << Attr("name", m.name) << Attr("rgba", A(m.rgba)) << Attr("specular", Num(m.specular))
       << Attr("shininess", Num(m.shininess)) << Attr("reflectance", Num(m.reflectance));
    if (!m.texture.empty()) os << Attr("texture", m.texture) << Attr("texrepeat", A(m.texrepeat));
    os << "/>\n";
  }
  for (const Mesh& m : meshes) os << "    <mesh" << Attr("name", m.name) << Attr("file", m.name + ".stl") << "/>\n";
  os << "  </asset>\n";
  os << "  <worldbody>\n";
  for (const Light& l : lights) {
    os << "    <light" << Attr("name", l.name) << Attr("pos", V3(l.pos)) << Attr("dir", V3(l.dir))
       << Attr("directional", l.directional ? "true" : "false") << Attr("castshadow", l.castshadow ? "true" : "false")
       << Attr("diffuse", A(l.diffuse)) << Attr("specular", A(l.specular)) << Attr("ambient", A(l.ambient)) << "/>\n";
  }
  WriteBody(os, world, "  ", true);
  os << "  </worldbody>\n";
  if (!excludes.empty()) {
    os << "  <contact>\n";
    for (const ContactExclude& e : excludes) {
      os << "    <exclude" << Attr("body1", e.body1) << Attr("body2", e.body2) << "/>\n";
    }
    os << "  </contact>\n";
  }
  if (!couplings.empty() || !welds.empty()) {
    os << "  <equality>\n";
    for (const JointCoupling& c : couplings) {
      os << "    <joint" << Attr("name", c.name) << Attr("joint1", c.joint_follower) << Attr("joint2", c.joint_leader)
         << Attr("polycoef", Num(c.offset) + " " + Num(c.multiplier) + " 0 0 0")
         << " solref=\"0.004 1\" solimp=\"0.95 0.99 0.001\"/>\n";  // stiff, like a URDF <mimic>
    }
    for (const Weld& w : welds) {
      os << "    <weld" << Attr("name", w.name) << Attr("body1", w.body1) << Attr("body2", w.body2)
         << Attr("active", w.active ? "true" : "false") << Attr("solref", w.solref) << "/>\n";
    }
    os << "  </equality>\n";
  }
  if (!actuators.empty()) {
    os << "  <actuator>\n";
    for (const PositionActuator& a : actuators) {
      // MuJoCo 2.2's <position> takes only kp; <general> with an affine bias is the same servo.
      os << "    <general" << Attr("name", a.name) << Attr("joint", a.joint)
         << " gaintype=\"fixed\" biastype=\"affine\"" << Attr("gainprm", Num(a.kp))
         << Attr("biasprm", "0 " + Num(-a.kp) + " 0") << Attr("ctrllimited", "true")
         << Attr("ctrlrange", A(a.ctrlrange));
      if (a.forcelimit > 0) {
        os << Attr("forcelimited", "true") << Attr("forcerange", Num(-a.forcelimit) + " " + Num(a.forcelimit));
      }
      os << "/>\n";
    }
    os << "  </actuator>\n";
  }
  os << "</mujoco>\n";
  return os.str();
}

Body* FindBody(Body& root, const std::string& name) {
  if (root.name == name) return &root;
  for (Body& c : root.children) {
    if (Body* found = FindBody(c, name)) return found;
  }
  return nullptr;
}

const Body* FindBody(const Body& root, const std::string& name) {
  if (root.name == name) return &root;
  for (const Body& c : root.children) {
    if (const Body* found = FindBody(c, name)) return found;
  }
  return nullptr;
}

}  // namespace mjbench::sim
