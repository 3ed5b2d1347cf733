// Scene's per-episode edits (scene.h): each setter writes the compiled model's own field, and
// RestoreCompiled() copies the snapshot taken right after compilation back over every field a
// setter may have written.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/scene.h"

namespace mjbench::sim {

struct Scene::Compiled {
  std::vector<mjtNum> body_pos, body_quat, body_mass, body_subtreemass, body_inertia, body_invweight0, body_ipos,
      body_iquat;
  std::vector<mjtNum> dof_invweight0, jnt_pos, jnt_range, site_pos;
  std::vector<mjtNum> geom_size, geom_rbound, geom_friction, geom_pos, geom_quat;
  std::vector<float> geom_rgba, mat_rgba, mat_texrepeat, light_diffuse, light_specular;
  std::vector<int> geom_matid, geom_priority;
  std::vector<mjtByte> geom_sameframe, body_sameframe;
  std::vector<mjtNum> cam_pos, cam_quat, cam_pos0, cam_poscom0, cam_mat0;
  std::vector<mjtByte> eq_active;
  std::vector<mjtNum> eq_data;
};

namespace {

template <typename T>
std::vector<T> Copy(const T* from, int count) {
  return std::vector<T>(from, from + count);
}

template <typename T>
void Put(const std::vector<T>& from, T* to) {
  std::copy(from.begin(), from.end(), to);
}

void RequireFinite(const char* what, const double* v, int n) {
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(v[k])) throw std::invalid_argument(std::string(what) + " must be finite");
  }
}

// Writes a pose into MuJoCo's pos (3) and quat (4, wxyz) arrays, the quaternion normalised.
void WritePose(const Vec3& position, const Quat& orientation, mjtNum* pos, mjtNum* quat) {
  RequireFinite("a position", position.data(), 3);
  const Quat n = orientation.normalized();
  for (int k = 0; k < 3; ++k) pos[k] = position[k];
  quat[0] = n.w();
  quat[1] = n.x();
  quat[2] = n.y();
  quat[3] = n.z();
}

}  // namespace

void Scene::SnapshotCompiled() {
  const mjModel* m = model_;
  auto c = std::make_shared<Compiled>();
  c->body_pos = Copy(m->body_pos, 3 * m->nbody);
  c->body_quat = Copy(m->body_quat, 4 * m->nbody);
  c->body_mass = Copy(m->body_mass, m->nbody);
  c->body_subtreemass = Copy(m->body_subtreemass, m->nbody);
  c->body_inertia = Copy(m->body_inertia, 3 * m->nbody);
  c->body_invweight0 = Copy(m->body_invweight0, 2 * m->nbody);
  c->body_ipos = Copy(m->body_ipos, 3 * m->nbody);
  c->body_iquat = Copy(m->body_iquat, 4 * m->nbody);
  c->dof_invweight0 = Copy(m->dof_invweight0, m->nv);
  c->jnt_pos = Copy(m->jnt_pos, 3 * m->njnt);
  c->jnt_range = Copy(m->jnt_range, 2 * m->njnt);
  c->site_pos = Copy(m->site_pos, 3 * m->nsite);
  c->geom_size = Copy(m->geom_size, 3 * m->ngeom);
  c->geom_rbound = Copy(m->geom_rbound, m->ngeom);
  c->geom_friction = Copy(m->geom_friction, 3 * m->ngeom);
  c->geom_pos = Copy(m->geom_pos, 3 * m->ngeom);
  c->geom_quat = Copy(m->geom_quat, 4 * m->ngeom);
  c->geom_rgba = Copy(m->geom_rgba, 4 * m->ngeom);
  c->geom_matid = Copy(m->geom_matid, m->ngeom);
  c->geom_priority = Copy(m->geom_priority, m->ngeom);
  c->geom_sameframe = Copy(m->geom_sameframe, m->ngeom);
  c->body_sameframe = Copy(m->body_sameframe, m->nbody);
  c->mat_rgba = Copy(m->mat_rgba, 4 * m->nmat);
  c->mat_texrepeat = Copy(m->mat_texrepeat, 2 * m->nmat);
  c->light_diffuse = Copy(m->light_diffuse, 3 * m->nlight);
  c->light_specular = Copy(m->light_specular, 3 * m->nlight);
  c->cam_pos = Copy(m->cam_pos, 3 * m->ncam);
  c->cam_quat = Copy(m->cam_quat, 4 * m->ncam);
  c->cam_pos0 = Copy(m->cam_pos0, 3 * m->ncam);
  c->cam_poscom0 = Copy(m->cam_poscom0, 3 * m->ncam);
  c->cam_mat0 = Copy(m->cam_mat0, 9 * m->ncam);
  c->eq_active = Copy(m->eq_active, m->neq);
  c->eq_data = Copy(m->eq_data, mjNEQDATA * m->neq);
  compiled_ = std::move(c);
  body_scale_.assign(static_cast<size_t>(m->nbody), 1.0);
}

void Scene::RestoreCompiled() {
  const Compiled& c = *compiled_;
  mjModel* m = model_;
  Put(c.body_pos, m->body_pos);
  Put(c.body_quat, m->body_quat);
  Put(c.body_mass, m->body_mass);
  Put(c.body_subtreemass, m->body_subtreemass);
  Put(c.body_inertia, m->body_inertia);
  Put(c.body_invweight0, m->body_invweight0);
  Put(c.body_ipos, m->body_ipos);
  Put(c.body_iquat, m->body_iquat);
  Put(c.dof_invweight0, m->dof_invweight0);
  Put(c.jnt_pos, m->jnt_pos);
  Put(c.jnt_range, m->jnt_range);
  Put(c.site_pos, m->site_pos);
  body_scale_.assign(static_cast<size_t>(m->nbody), 1.0);
  Put(c.geom_size, m->geom_size);
  Put(c.geom_rbound, m->geom_rbound);
  Put(c.geom_friction, m->geom_friction);
  Put(c.geom_pos, m->geom_pos);
  Put(c.geom_quat, m->geom_quat);
  Put(c.geom_rgba, m->geom_rgba);
  Put(c.geom_matid, m->geom_matid);
  Put(c.geom_priority, m->geom_priority);
  Put(c.geom_sameframe, m->geom_sameframe);
  Put(c.body_sameframe, m->body_sameframe);
  Put(c.mat_rgba, m->mat_rgba);
  Put(c.mat_texrepeat, m->mat_texrepeat);
  Put(c.light_diffuse, m->light_diffuse);
  Put(c.light_specular, m->light_specular);
  Put(c.cam_pos, m->cam_pos);
  Put(c.cam_quat, m->cam_quat);
  Put(c.cam_pos0, m->cam_pos0);
  Put(c.cam_poscom0, m->cam_poscom0);
  Put(c.cam_mat0, m->cam_mat0);
  Put(c.eq_active, m->eq_active);
  Put(c.eq_data, m->eq_data);
  ++revision_;
}

void Scene::CheckId(const char* kind, int id, int count) const {
  if (id < 0 || id >= count) {
    throw std::out_of_range(std::string(kind) + " id " + std::to_string(id) + " is out of range; the scene has " +
                            std::to_string(count));
  }
}

int Scene::GeomId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_GEOM, name.c_str());
  if (id < 0) throw std::invalid_argument("unknown geom '" + name + "'");
  return id;
}

int Scene::LightId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_LIGHT, name.c_str());
  if (id < 0) throw std::invalid_argument("unknown light '" + name + "'");
  return id;
}

int Scene::MaterialId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_MATERIAL, name.c_str());
  if (id < 0) throw std::invalid_argument("unknown material '" + name + "'");
  return id;
}

void Scene::SetStaticBodyPose(int body, const Vec3& position, const Quat& orientation) {
  CheckId("body", body, model_->nbody);
  if (model_->body_jntnum[body] != 0) throw std::invalid_argument("body '" + BodyName(body) + "' is not static");
  WritePose(position, orientation, model_->body_pos + 3 * body, model_->body_quat + 4 * body);
  ++revision_;
}

void Scene::SetGeomRgba(int geom, const Rgba& rgba) {
  CheckId("geom", geom, model_->ngeom);
  for (int k = 0; k < 4; ++k) model_->geom_rgba[4 * geom + k] = static_cast<float>(rgba[k]);
}

void Scene::SetBodyRgba(int body, const Rgba& rgba) {
  CheckId("body", body, model_->nbody);
  for (int g = 0; g < model_->ngeom; ++g) {
    if (model_->geom_bodyid[g] == body) SetGeomRgba(g, rgba);
  }
}

void Scene::SetGeomMaterial(int geom, int material) {
  CheckId("geom", geom, model_->ngeom);
  if (material != -1) CheckId("material", material, model_->nmat);
  model_->geom_matid[geom] = material;
}

void Scene::SetMaterialRgba(int material, const Rgba& rgba) {
  CheckId("material", material, model_->nmat);
  for (int k = 0; k < 4; ++k) model_->mat_rgba[4 * material + k] = static_cast<float>(rgba[k]);
}

void Scene::SetMaterialTexRepeat(int material, double u, double v) {
  CheckId("material", material, model_->nmat);
  if (!(u > 0) || !(v > 0) || !std::isfinite(u) || !std::isfinite(v)) {
    throw std::invalid_argument("texture repeats must be positive and finite");
  }
  model_->mat_texrepeat[2 * material] = static_cast<float>(u);
  model_->mat_texrepeat[2 * material + 1] = static_cast<float>(v);
}

void Scene::SetTextureImage(int texture, const std::vector<uint8_t>& rgb, int size) {
  CheckId("texture", texture, model_->ntex);
  const int width = model_->tex_width[texture], height = model_->tex_height[texture];
  const int faces = model_->tex_type[texture] == mjTEXTURE_2D ? 1 : 6;
  if (width != size || height != faces * size) {
    throw std::invalid_argument("texture " + std::to_string(texture) + " is " + std::to_string(width) + "x" +
                                std::to_string(height / faces) + " per face; an image of " + std::to_string(size) +
                                "x" + std::to_string(size) + " cannot go into it");
  }
  const size_t face = static_cast<size_t>(size) * size * 3;
  if (rgb.size() != face) {
    throw std::invalid_argument("a " + std::to_string(size) + "x" + std::to_string(size) + " RGB image has " +
                                std::to_string(face) + " bytes, not " + std::to_string(rgb.size()));
  }
  mjtByte* to = model_->tex_rgb + model_->tex_adr[texture];
  for (int f = 0; f < faces; ++f) std::copy(rgb.begin(), rgb.end(), to + f * face);
  ++texture_revisions_.at(static_cast<size_t>(texture));
}

void Scene::SetGeomSize(int geom, const Vec3& size) {
  CheckId("geom", geom, model_->ngeom);
  RequireFinite("a geom size", size.data(), 3);
  const mjtNum* s = size.data();
  double rbound = 0.0;
  switch (model_->geom_type[geom]) {
    case mjGEOM_SPHERE:
      rbound = s[0];
      break;
    case mjGEOM_CAPSULE:
      rbound = s[0] + s[1];
      break;
    case mjGEOM_CYLINDER:
      rbound = std::sqrt(s[0] * s[0] + s[1] * s[1]);
      break;
    case mjGEOM_ELLIPSOID:
      rbound = std::max({s[0], s[1], s[2]});
      break;
    case mjGEOM_BOX:
      rbound = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
      break;
    default:
      throw std::invalid_argument("geom " + std::to_string(geom) +
                                  " is a mesh or plane; only primitives can be resized");
  }
  if (size.minCoeff() < 0 || rbound <= 0) throw std::invalid_argument("geom sizes must be positive");
  for (int k = 0; k < 3; ++k) model_->geom_size[3 * geom + k] = s[k];
  model_->geom_rbound[geom] = rbound;
  ++revision_;
}

void Scene::SetGeomLocalPose(int geom, const Vec3& position, const Quat& orientation) {
  CheckId("geom", geom, model_->ngeom);
  WritePose(position, orientation, model_->geom_pos + 3 * geom, model_->geom_quat + 4 * geom);
  // MuJoCo 2.2 skips geom_pos and geom_quat of a geom compiled at its body's (or inertial) frame.
  model_->geom_sameframe[geom] = 0;
  ++revision_;
}

void Scene::SetGeomFriction(int geom, const Vec3& friction) {
  CheckId("geom", geom, model_->ngeom);
  RequireFinite("a friction", friction.data(), 3);
  if (friction.minCoeff() < 0) throw std::invalid_argument("friction coefficients must be non-negative");
  for (int k = 0; k < 3; ++k) model_->geom_friction[3 * geom + k] = friction[k];
}

void Scene::SetGeomPriority(int geom, int priority) {
  CheckId("geom", geom, model_->ngeom);
  model_->geom_priority[geom] = priority;
}

void Scene::SetBodyMass(int body, double mass) {
  CheckId("body", body, model_->nbody);
  if (!(mass > 0) || !std::isfinite(mass)) {
    throw std::invalid_argument("mass " + std::to_string(mass) + " of body '" + BodyName(body) + "' must be positive");
  }
  const double old = model_->body_mass[body];
  if (!(old > 0)) throw std::invalid_argument("body '" + BodyName(body) + "' has no mass to scale");
  const double factor = mass / old;
  model_->body_mass[body] = mass;
  for (int k = 0; k < 3; ++k) model_->body_inertia[3 * body + k] *= factor;
  // The constraint solver's per-body and per-dof weights (set at compile time) follow the mass;
  // exact for a body on its own free joint, the case COLOSSEUM's mass factor changes.
  for (int k = 0; k < 2; ++k) model_->body_invweight0[2 * body + k] /= factor;
  for (int d = model_->body_dofadr[body]; d >= 0 && d < model_->body_dofadr[body] + model_->body_dofnum[body]; ++d) {
    model_->dof_invweight0[d] /= factor;
  }
  for (int b = body; b >= 0; b = b == 0 ? -1 : model_->body_parentid[b]) model_->body_subtreemass[b] += mass - old;
}

void Scene::SetBodyInertial(int body, double mass, const Vec3& centre, const Vec3& inertia) {
  CheckId("body", body, model_->nbody);
  RequireFinite("a centre of mass", centre.data(), 3);
  RequireFinite("an inertia", inertia.data(), 3);
  if (!(inertia.minCoeff() > 0)) throw std::invalid_argument("principal inertias must be positive");
  // A body MuJoCo compiled as simple (its mass matrix diagonal: inertial frame at the body
  // frame) is solved with that shortcut, which a moved centre of mass would break.
  if (model_->body_simple[body] != 0) {
    throw std::invalid_argument("body '" + BodyName(body) +
                                "' was compiled with its centre of mass at its frame; give it an off-centre "
                                "inertial at compile time to move its centre of mass later");
  }
  SetBodyMass(body, mass);  // the mass, the solver weights and the subtree masses
  for (int k = 0; k < 3; ++k) {
    model_->body_ipos[3 * body + k] = centre[k];
    model_->body_inertia[3 * body + k] = inertia[k];
  }
  model_->body_iquat[4 * body] = 1;
  model_->body_iquat[4 * body + 1] = model_->body_iquat[4 * body + 2] = model_->body_iquat[4 * body + 3] = 0;
  model_->body_sameframe[body] = 0;
}

void Scene::ScaleBody(int body, double factor) {
  CheckId("body", body, model_->nbody);
  if (body == 0) throw std::invalid_argument("the world body cannot be scaled");
  if (!(factor > 0) || !std::isfinite(factor)) {
    throw std::invalid_argument("scale " + std::to_string(factor) + " of body '" + BodyName(body) +
                                "' must be positive and finite");
  }
  mjModel* m = model_;
  // The body and its descendants (a child's id is larger than its parent's).
  std::vector<bool> inside(static_cast<size_t>(m->nbody), false);
  inside[static_cast<size_t>(body)] = true;
  for (int b = body + 1; b < m->nbody; ++b)
    inside[static_cast<size_t>(b)] = inside[static_cast<size_t>(m->body_parentid[b])];
  for (int g = 0; g < m->ngeom; ++g) {
    if (!inside[static_cast<size_t>(m->geom_bodyid[g])]) continue;
    if (m->geom_type[g] == mjGEOM_MESH || m->geom_type[g] == mjGEOM_PLANE) {
      throw std::invalid_argument("body '" + BodyName(body) + "' has a mesh or plane geom, which cannot be scaled");
    }
  }
  const double mass_factor = factor * factor * factor, inertia_factor = mass_factor * factor * factor;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!inside[static_cast<size_t>(m->geom_bodyid[g])]) continue;
    for (int k = 0; k < 3; ++k) {
      m->geom_size[3 * g + k] *= factor;
      m->geom_pos[3 * g + k] *= factor;
    }
    m->geom_rbound[g] *= factor;
  }
  for (int s = 0; s < m->nsite; ++s) {
    if (inside[static_cast<size_t>(m->site_bodyid[s])]) {
      for (int k = 0; k < 3; ++k) m->site_pos[3 * s + k] *= factor;
    }
  }
  for (int j = 0; j < m->njnt; ++j) {
    if (!inside[static_cast<size_t>(m->jnt_bodyid[j])]) continue;
    for (int k = 0; k < 3; ++k) m->jnt_pos[3 * j + k] *= factor;
    if (m->jnt_type[j] == mjJNT_SLIDE) {
      m->jnt_range[2 * j] *= factor;
      m->jnt_range[2 * j + 1] *= factor;
    }
  }
  for (int b = body; b < m->nbody; ++b) {
    if (!inside[static_cast<size_t>(b)]) continue;
    if (b != body) {
      for (int k = 0; k < 3; ++k) m->body_pos[3 * b + k] *= factor;
    }
    for (int k = 0; k < 3; ++k) {
      m->body_ipos[3 * b + k] *= factor;
      m->body_inertia[3 * b + k] *= inertia_factor;
    }
    const double old = m->body_mass[b];
    m->body_mass[b] *= mass_factor;
    m->body_invweight0[2 * b] /= mass_factor;
    m->body_invweight0[2 * b + 1] /= inertia_factor;
    for (int d = m->body_dofadr[b]; d >= 0 && d < m->body_dofadr[b] + m->body_dofnum[b]; ++d) {
      m->dof_invweight0[d] /= mass_factor;
    }
    for (int a = b; a >= 0; a = a == 0 ? -1 : m->body_parentid[a]) m->body_subtreemass[a] += m->body_mass[b] - old;
    body_scale_[static_cast<size_t>(b)] *= factor;
  }
  ++revision_;
}

void Scene::SetLightDiffuse(int light, const std::array<double, 3>& rgb) {
  CheckId("light", light, model_->nlight);
  RequireFinite("a light colour", rgb.data(), 3);
  for (int k = 0; k < 3; ++k) model_->light_diffuse[3 * light + k] = static_cast<float>(rgb[k]);
}

void Scene::SetLightSpecular(int light, const std::array<double, 3>& rgb) {
  CheckId("light", light, model_->nlight);
  RequireFinite("a light colour", rgb.data(), 3);
  for (int k = 0; k < 3; ++k) model_->light_specular[3 * light + k] = static_cast<float>(rgb[k]);
}

void Scene::SetCameraPose(int camera, const Vec3& position, const Quat& orientation) {
  CheckId("camera", camera, model_->ncam);
  WritePose(position, orientation, model_->cam_pos + 3 * camera, model_->cam_quat + 4 * camera);
  ++revision_;
}

void Scene::ActivateWeld(int weld, const Vec3& relative_position, const Quat& relative_orientation) {
  CheckId("equality", weld, model_->neq);
  // eq_data of a 2.2 weld: anchor (3), relative pose of body2 in body1 (3 + 4), torque scale.
  mjtNum* data = model_->eq_data + mjNEQDATA * weld;
  data[0] = data[1] = data[2] = 0.0;
  for (int k = 0; k < 3; ++k) data[3 + k] = relative_position[k];
  data[6] = relative_orientation.w();
  data[7] = relative_orientation.x();
  data[8] = relative_orientation.y();
  data[9] = relative_orientation.z();
  model_->eq_active[weld] = 1;
}

void Scene::DeactivateWeld(int weld) {
  CheckId("equality", weld, model_->neq);
  model_->eq_active[weld] = 0;
}

bool Scene::WeldActive(int weld) const {
  CheckId("equality", weld, model_->neq);
  return model_->eq_active[weld] != 0;
}

}  // namespace mjbench::sim
