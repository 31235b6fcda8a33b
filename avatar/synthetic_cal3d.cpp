#include "avatar/synthetic_cal3d.h"

#include "avatar/cal3d_character.h"

#include <cal3d/cal3d.h>
#include <cal3d/corekeyframe.h>
#include <cal3d/coretrack.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace glcave::avatar {

float cylinderWeight(const CylinderSpec& spec, int bone, float x) {
  const float seg = spec.length / static_cast<float>(spec.bones);
  // Weight of the bones on either side of joint j (at x = j * seg) ramps over [-blend, blend].
  auto ramp = [&](int joint) {  // weight of the child bone at joint `joint`
    const float d = x - static_cast<float>(joint) * seg;
    return std::clamp(0.5f + d / (2 * spec.blend), 0.f, 1.f);
  };
  float w_start = bone == 0 ? 1.f : ramp(bone);                       // rises into this bone
  float w_end = bone == spec.bones - 1 ? 1.f : 1.f - ramp(bone + 1);  // falls into the next
  return std::min(w_start, w_end);
}

bool writeCylinder(const std::string& dir, const std::string& name, const CylinderSpec& spec,
                   bool xml, std::string* error) {
  std::filesystem::create_directories(dir);
  const float seg = spec.length / static_cast<float>(spec.bones);
  const std::string base = dir + "/" + name;
  const char* ext[4] = {xml ? ".xsf" : ".csf", xml ? ".xmf" : ".cmf", xml ? ".xaf" : ".caf",
                        xml ? ".xrf" : ".crf"};

  // Skeleton: bone i at (seg, 0, 0) from its parent, no rotation at bind.
  CalCoreSkeletonPtr skel = new CalCoreSkeleton();
  for (int i = 0; i < spec.bones; ++i) {
    auto* b = new CalCoreBone("bone" + std::to_string(i));
    b->setParentId(i - 1);
    b->setTranslation(CalVector(i == 0 ? 0.f : seg, 0, 0));
    b->setRotation(CalQuaternion(0, 0, 0, 1));
    b->setCoreSkeleton(skel.get());
    const int id = skel->addCoreBone(b);
    skel->mapCoreBoneName(id, b->getName());
    if (i > 0) skel->getCoreBone(i - 1)->addChildId(id);
  }
  skel->calculateState();
  // Bone space: the inverse of each bone's absolute bind transform.
  for (auto* b : skel->getVectorCoreBone()) {
    CalQuaternion r = b->getRotationAbsolute();
    r.invert();
    CalVector t = b->getTranslationAbsolute();
    t *= r;
    t = CalVector(-t.x, -t.y, -t.z);
    b->setRotationBoneSpace(r);
    b->setTranslationBoneSpace(t);
  }

  // Mesh: rings of `around` vertices, two triangles per quad, weights from cylinderWeight.
  CalCoreMeshPtr mesh = new CalCoreMesh();
  auto* sub = new CalCoreSubmesh();
  const int nv = (spec.rings + 1) * spec.around, nf = 2 * spec.rings * spec.around;
  sub->reserve(nv, 1, nf, 0);
  sub->setCoreMaterialThreadId(0);
  sub->setLodCount(0);
  for (int r = 0; r <= spec.rings; ++r) {
    const float x = spec.length * static_cast<float>(r) / static_cast<float>(spec.rings);
    for (int a = 0; a < spec.around; ++a) {
      const float phi =
          2 * static_cast<float>(M_PI) * static_cast<float>(a) / static_cast<float>(spec.around);
      CalCoreSubmesh::Vertex v;
      v.position = CalVector(x, spec.radius * std::cos(phi), spec.radius * std::sin(phi));
      v.normal = CalVector(0, std::cos(phi), std::sin(phi));
      v.collapseId = -1;
      v.faceCollapseCount = 0;
      for (int b = 0; b < spec.bones; ++b) {
        const float w = cylinderWeight(spec, b, x);
        if (w > 0) v.vectorInfluence.push_back({b, w});
      }
      const int id = r * spec.around + a;
      sub->setVertex(id, v);
      sub->setTextureCoordinate(
          id, 0, {static_cast<float>(a) / static_cast<float>(spec.around), x / spec.length});
    }
  }
  int f = 0;
  for (int r = 0; r < spec.rings; ++r)
    for (int a = 0; a < spec.around; ++a) {
      const int a1 = (a + 1) % spec.around;
      const CalIndex i00 = static_cast<CalIndex>(r * spec.around + a),
                     i01 = static_cast<CalIndex>(r * spec.around + a1),
                     i10 = static_cast<CalIndex>((r + 1) * spec.around + a),
                     i11 = static_cast<CalIndex>((r + 1) * spec.around + a1);
      sub->setFace(f++, {{i00, i10, i11}});
      sub->setFace(f++, {{i00, i11, i01}});
    }
  mesh->addCoreSubmesh(sub);

  // Animation: every bone after the first bends about +z, 0 -> bend_degrees -> 0.
  CalCoreAnimationPtr anim = new CalCoreAnimation();
  anim->setDuration(spec.duration);
  for (int i = 0; i < spec.bones; ++i) {
    auto* track = new CalCoreTrack();
    track->create();
    track->setCoreBoneId(i);
    for (int k = 0; k < 3; ++k) {
      auto* key = new CalCoreKeyframe();
      key->create();
      key->setTime(spec.duration * static_cast<float>(k) / 2);
      key->setTranslation(skel->getCoreBone(i)->getTranslation());
      const float angle =
          i == 0 || k != 1 ? 0.f : spec.bend_degrees * static_cast<float>(M_PI) / 180;
      key->setRotation(CalQuaternion(0, 0, std::sin(angle / 2), std::cos(angle / 2)));
      track->addCoreKeyframe(key);
    }
    anim->addCoreTrack(track);
  }

  CalCoreMaterialPtr mat = new CalCoreMaterial();
  mat->getDiffuseColor() = {200, 150, 100, 255};
  mat->getAmbientColor() = {50, 40, 30, 255};
  mat->getSpecularColor() = {0, 0, 0, 255};
  if (!spec.texture.empty()) {
    mat->reserve(1);
    CalCoreMaterial::Map map;
    map.strFilename = spec.texture;
    map.userData = nullptr;
    mat->setMap(0, map);
  }

  auto fail = [&](const std::string& what) {
    *error = base + what + ": CalSaver failed: " + CalError::getLastErrorDescription();
    return false;
  };
  if (!CalSaver::saveCoreSkeleton(base + ext[0], skel.get())) return fail(ext[0]);
  if (!CalSaver::saveCoreMesh(base + ext[1], mesh.get())) return fail(ext[1]);
  const bool saved = CalSaver::saveCoreAnimation(base + ext[2], anim.get());
  freeTracks(anim.get());
  if (!saved) return fail(ext[2]);
  if (!CalSaver::saveCoreMaterial(base + ext[3], mat.get())) return fail(ext[3]);
  std::ofstream cfg(base + ".cfg");
  cfg << "# " << name << ": a " << spec.bones << "-bone cylinder written by glcave's tests\n"
      << "skeleton=" << name << ext[0] << "\nmesh=" << name << ext[1] << "\nanimation=" << name
      << ext[2] << "\nmaterial=" << name << ext[3] << "\n";
  if (!cfg) {
    *error = base + ".cfg: cannot write";
    return false;
  }
  return true;
}

}  // namespace glcave::avatar
