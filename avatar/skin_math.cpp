#include "avatar/skin_math.h"

#include <cmath>

namespace glcave::avatar {

Mat3x4 Mat3x4::fromRotationTranslation(const glm::mat3& r, const glm::vec3& t) {
  Mat3x4 m;
  for (int i = 0; i < 3; ++i) m.row[i] = {r[0][i], r[1][i], r[2][i], t[i]};  // glm: r[col][row]
  return m;
}

Mat3x4 Mat3x4::fromMat4(const glm::mat4& a) {
  Mat3x4 m;
  for (int i = 0; i < 3; ++i) m.row[i] = {a[0][i], a[1][i], a[2][i], a[3][i]};
  return m;
}

glm::vec3 Mat3x4::transformPoint(const glm::vec3& p) const {
  const glm::vec4 h(p, 1);
  return {glm::dot(row[0], h), glm::dot(row[1], h), glm::dot(row[2], h)};
}

glm::vec3 Mat3x4::transformVector(const glm::vec3& v) const {
  const glm::vec4 h(v, 0);
  return {glm::dot(row[0], h), glm::dot(row[1], h), glm::dot(row[2], h)};
}

glm::mat3 Mat3x4::rotation() const {
  glm::mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[j][i] = row[i][j];
  return r;
}

namespace {
glm::vec4 qmul(const glm::vec4& a, const glm::vec4& b) {  // Hamilton product, (x, y, z, w)
  const glm::vec3 av(a), bv(b);
  const glm::vec3 v = a.w * bv + b.w * av + glm::cross(av, bv);
  return {v, a.w * b.w - glm::dot(av, bv)};
}
}  // namespace

DualQuat DualQuat::fromRotationTranslation(const glm::quat& r, const glm::vec3& t) {
  DualQuat q;
  q.real = {r.x, r.y, r.z, r.w};
  q.dual = 0.5f * qmul(glm::vec4(t, 0), q.real);
  return q;
}

DualQuat DualQuat::fromRigid(const Mat3x4& m) {
  return fromRotationTranslation(glm::normalize(glm::quat_cast(m.rotation())), m.translation());
}

glm::vec3 DualQuat::translation() const {
  // t = 2 dual real*  (vector part)
  const glm::vec4 conj(-real.x, -real.y, -real.z, real.w);
  return glm::vec3(2.0f * qmul(dual, conj));
}

glm::vec3 DualQuat::transformPoint(const glm::vec3& p) const {
  return transformVector(p) + translation();
}

glm::vec3 DualQuat::transformVector(const glm::vec3& v) const {
  const glm::vec3 r(real);
  return v + 2.0f * glm::cross(r, glm::cross(r, v) + real.w * v);
}

const char* skinningName(Skinning s) {
  return s == Skinning::Dqs ? "dqs" : "lbs";
}

glm::vec3 skinLbs(const Mat3x4* palette, const Influences& in, const glm::vec3& p) {
  glm::vec3 out(0);
  float total = 0;
  for (int k = 0; k < 4; ++k) {
    if (in.weight[k] == 0) continue;
    out += in.weight[k] * palette[in.bone[k]].transformPoint(p);
    total += in.weight[k];
  }
  return total > 0 ? out : p;
}

DualQuat blendDqs(const DualQuat* palette, const Influences& in) {
  glm::vec4 br(0), bd(0);
  const glm::vec4 pivot = palette[in.bone[0]].real;
  float total = 0;
  for (int k = 0; k < 4; ++k) {
    if (in.weight[k] == 0) continue;
    const DualQuat& q = palette[in.bone[k]];
    // Antipodality: q and -q are the same rotation; blend on the pivot's hemisphere.
    const float w = glm::dot(pivot, q.real) < 0 ? -in.weight[k] : in.weight[k];
    br += w * q.real;
    bd += w * q.dual;
    total += in.weight[k];
  }
  DualQuat c;
  const float len = glm::length(br);
  if (total <= 0 || len <= 0) return c;
  c.real = br / len;
  c.dual = bd / len;
  // With c normalised by the real part only, the dual part may keep a component along the
  // real part; translation() takes the vector part of 2 c_d c_r*, which ignores it (Kavan
  // et al. 2007, eq. 4 and the normalisation of section 3).
  return c;
}

glm::vec3 skinDqs(const DualQuat* palette, const Influences& in, const glm::vec3& p) {
  return blendDqs(palette, in).transformPoint(p);
}

float polygonArea(const glm::vec3* points, int count, const glm::vec3& normal) {
  glm::vec3 sum(0);
  for (int i = 0; i < count; ++i) sum += glm::cross(points[i], points[(i + 1) % count]);
  return 0.5f * std::fabs(glm::dot(sum, glm::normalize(normal)));
}

}  // namespace glcave::avatar
