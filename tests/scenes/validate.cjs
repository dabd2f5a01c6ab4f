// Khronos's glTF validator (npm gltf-validator) on each file: prints its error and warning counts and the first
// messages, and exits 1 when any file has an error or a warning. Usage: node validate.cjs NODE_MODULES FILE...
const fs = require('fs');
const path = require('path');
const validator = require(path.resolve(process.argv[2], 'gltf-validator'));
(async () => {
  let bad = 0;
  for (const f of process.argv.slice(3)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), {
      uri: path.basename(f),
      externalResourceFunction: (uri) => new Promise((resolve, reject) => {
        try { resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(f), decodeURIComponent(uri))))); }
        catch (e) { reject(e.toString()); }
      }),
    });
    const i = report.issues;
    console.log(`${path.basename(f)}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos`);
    for (const m of i.messages.filter((m) => m.severity <= 1).slice(0, 5)) console.log(`  ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (i.numErrors || i.numWarnings) ++bad;
  }
  process.exit(bad ? 1 : 0);
})();
