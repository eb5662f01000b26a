// Validate glTF files with the Khronos glTF-Validator.
// Input (stdin, JSON): {"files": ["a.glb", "b.gltf", ...]}.
// Output (stdout, JSON): {"a.glb": <the validator's report>, ...}; the report's
// issues.numErrors / numWarnings / numInfos / numHints and issues.messages are
// what tests/test_gltf.py reads.
import { readFileSync } from "node:fs";
import { validateBytes } from "gltf-validator";

const request = JSON.parse(readFileSync(0, "utf8"));
const reports = {};
for (const file of request.files) {
  // Every severity is reported (maxIssues 0 means no limit); no issue is ignored.
  reports[file] = await validateBytes(new Uint8Array(readFileSync(file)), {
    uri: file, maxIssues: 0, writeTimestamp: false,
  });
}
process.stdout.write(JSON.stringify(reports));
