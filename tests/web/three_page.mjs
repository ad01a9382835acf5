// In headless Chromium: load a handrig .glb with three.js's GLTFLoader + DRACOLoader (decoder
// served from node_modules/three/examples/jsm/libs/draco/), then drive it the way three.js's
// XRHandMeshModel drives the WebXR reference hands: take gltf.scene.children[0], find each bone
// by its WebXR joint name, copy a pose into bone.position / bone.quaternion, and read back
// skinned vertex positions.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';

const draco = new DRACOLoader();
draco.setDecoderPath('/three/examples/jsm/libs/draco/');
const loader = new GLTFLoader();
loader.setDRACOLoader(draco);

// A model above handrig's part size is one glTF mesh of several primitives: three.js makes a
// SkinnedMesh of each, in order. Vertex i counts through them as handrig's reader merges them.
function locate(meshes, i) {
  for (const mesh of meshes) {
    const n = mesh.geometry.attributes.position.count;
    if (i < n) return [mesh, i];
    i -= n;
  }
  return [null, -1];
}

function skinnedPositions(meshes, indices) {
  const v = new THREE.Vector3();
  return indices.map((i) => {
    const [mesh, local] = locate(meshes, i);
    mesh.updateMatrixWorld(true);
    return mesh.getVertexPosition(local, v).applyMatrix4(mesh.matrixWorld).toArray();
  });
}

// check: {model, joints: [names], poses: {name: {position, quaternion}}, vertices: [indices]}
window.runCheck = async (check) => {
  const gltf = await loader.loadAsync('/models/' + check.model);
  // XRHandMeshModel: the model's object is the scene's first child, added under the hand.
  const sceneChildren = gltf.scene.children.length;
  const object = gltf.scene.children[0];
  const hand = new THREE.Group();
  hand.add(object);
  const meshes = [];
  object.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
  const mesh = meshes[0];
  const result = { sceneChildren, objectName: object.name, skinnedMesh: !!mesh, skinnedMeshes: meshes.length };
  // A take (handrig play --record) carries one clip of per-bone tracks.
  result.animations = gltf.animations.map((a) => ({ name: a.name, duration: a.duration, tracks: a.tracks.length,
                                                    targets: [...new Set(a.tracks.map((t) => t.name.split('.')[0]))] }));
  if (!mesh) return result;
  meshes.forEach((m) => { m.frustumCulled = false; });
  result.vertexCount = meshes.reduce((sum, m) => sum + m.geometry.attributes.position.count, 0);
  result.sharedSkeleton = meshes.every((m) => m.skeleton.bones.length === mesh.skeleton.bones.length &&
                                              m.skeleton.bones.every((b, i) => b === mesh.skeleton.bones[i]));
  result.skeletonBones = mesh.skeleton.bones.map((b) => b.name);
  result.boneTypes = mesh.skeleton.bones.map((b) => b.type);
  const bones = check.joints.map((name) => object.getObjectByName(name) ?? null);
  result.missingBones = check.joints.filter((name, i) => !bones[i]);
  result.boneParents = bones.map((b) => (b && b.parent ? b.parent.name : null));
  result.boneIsSkeletonBone = bones.map((b) => !!b && mesh.skeleton.bones.includes(b));
  hand.updateMatrixWorld(true);
  result.objectMatrixWorld = object.matrixWorld.toArray();
  result.bind = skinnedPositions(meshes, check.vertices);
  result.bindGeometry = check.vertices.map((i) => {
    const [m, local] = locate(meshes, i);
    return new THREE.Vector3().fromBufferAttribute(m.geometry.attributes.position, local).toArray();
  });
  // updateMesh(): copy the joint poses into the bones' local transforms.
  bones.forEach((bone, i) => {
    const pose = check.poses[check.joints[i]];
    if (!bone || !pose) return;
    bone.position.fromArray(pose.position);
    bone.quaternion.fromArray(pose.quaternion);
  });
  hand.updateMatrixWorld(true);
  result.posed = skinnedPositions(meshes, check.vertices);
  return result;
};
window.pageReady = true;
