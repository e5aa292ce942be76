// node validate_gltf.js VALIDATOR_DIR FILE...: each .glb/.gltf through the Khronos glTF-Validator
// (npm gltf-validator, installed by scripts/setup.sh); prints one JSON line per file (errors,
// warnings, infos, the first messages) and exits 1 if any file has an error or is unreadable.
const fs = require('fs');
const path = require('path');
const [dir, ...files] = process.argv.slice(2);
const validator = require(path.resolve(dir, 'node_modules', 'gltf-validator'));
(async () => {
    let failed = false;
    for (const file of files) {
        try {
            const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
                uri: path.basename(file),
                externalResourceFunction: () => Promise.reject(new Error('no external resources')),
            });
            const issues = report.issues;
            console.log(JSON.stringify({
                file, errors: issues.numErrors, warnings: issues.numWarnings,
                infos: issues.numInfos,
                messages: issues.messages.slice(0, 5).map(m => `${m.code} ${m.pointer || ''}: ${m.message}`),
            }));
            if (issues.numErrors > 0) failed = true;
        } catch (e) {
            console.log(JSON.stringify({file, error: String(e)}));
            failed = true;
        }
    }
    process.exit(failed ? 1 : 0);
})();
