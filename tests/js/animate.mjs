// Play a glTF file's animation with three.js, in node (no WebGL: loading and
// animating need no renderer), and report the world matrices of named nodes.
// Input (stdin, JSON): {"file": "a.glb", "nodes": ["name", ...], "times": [s, ...]}.
// Output (stdout, JSON): {"tracks": [{"name", "interpolation", "times"}],
//   "duration": clip seconds, "matrices": {"name": [[16 column-major], ...]}}.
//
// GLTFLoader.parse takes the file's bytes (a .glb, or a .gltf whose buffer is
// a data: URI, which three's FileLoader reads with node's fetch). One shim:
// FileLoader reports download progress with the browser's ProgressEvent,
// which node 20 lacks; the loader only needs it to be constructible. The other
// browser globals the loader touches (navigator, self.URL, createImageBitmap)
// are only used for images, and the exported files have none.
import { readFileSync } from "node:fs";
import { AnimationMixer, InterpolateLinear, LoopOnce } from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, { lengthComputable = false, loaded = 0, total = 0 } = {}) {
    super(type);
    Object.assign(this, { lengthComputable, loaded, total });
  }
};

const request = JSON.parse(readFileSync(0, "utf8"));
const bytes = readFileSync(request.file);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) =>
  new GLTFLoader().parse(data, "", resolve, reject));

if (gltf.animations.length !== 1) throw new Error(`expected 1 animation, got ${gltf.animations.length}`);
const clip = gltf.animations[0];
const nodes = request.nodes.map((name) => {
  const node = gltf.scene.getObjectByName(name);
  if (!node) throw new Error(`no node named ${name}`);
  return node;
});
const mixer = new AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
// Play once and hold the last pose: with the default LoopRepeat, t = duration
// would wrap to t = 0.
action.setLoop(LoopOnce, 1);
action.clampWhenFinished = true;
action.play();

const matrices = Object.fromEntries(request.nodes.map((name) => [name, []]));
for (const time of request.times) {
  action.reset();          // unpause after a clamped finish, rewind
  mixer.setTime(time);     // rewinds the mixer, then advances every action by time
  gltf.scene.updateMatrixWorld(true);
  nodes.forEach((node, i) => matrices[request.nodes[i]].push(Array.from(node.matrixWorld.elements)));
}
const tracks = clip.tracks.map((track) => ({
  name: track.name,
  interpolation: track.getInterpolation() === InterpolateLinear ? "LINEAR" : String(track.getInterpolation()),
  interpolant: track.createInterpolant().constructor.name,
  count: track.times.length,
}));
process.stdout.write(JSON.stringify({ tracks, duration: clip.duration, matrices }));
