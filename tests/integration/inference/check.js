// Checks the JSON lines `tactile echo --json` printed for the inference topics. Exits 1 with a message on the
// first violation, prints a one-line summary otherwise.
//   node check.js events FILE SENSOR COUNT [MODEL_PREFIX [SPAN]]  ContactEvent lines (SPAN: periods, default 22)
//   node check.js predicted FILE SENSOR HORIZONS ROWS COLS  PredictedFields lines
//   node check.js forecast FILE SENSOR HORIZONS             ContactForecast lines
//   node check.js diag FILE PROCESS SENSOR NAME=VALUE...    some Diagnostics line of PROCESS/SENSOR has these counters
//                                                           (VALUE may be >=N; NAME may be A+B, their sum),
//                                                           level=L, message~TEXT
//   node check.js diag-last FILE PROCESS SENSOR NAME=VALUE... the last Diagnostics line of PROCESS/SENSOR has them
//                                                           (the counters are cumulative: the run's totals)
const fs = require('fs');
const names = ['translational_slip', 'rotational_slip', 'rolling', 'stable', 'noncontact', 'making_contact',
               'breaking_contact'];
const [mode, file, ...args] = process.argv.slice(2);
const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim() !== '');
const msgs = lines.map((l, i) => { try { return JSON.parse(l); } catch (e) { fail(`line ${i + 1} is not JSON: ${l}`); } });
function fail(m) { console.log(`FAIL (${mode} ${file}): ${m}`); process.exit(1); }
const ns = (t) => BigInt(t.sec) * 1000000000n + BigInt(t.nanosec);
const period = 33333333n;  // 30 Hz, as the window rounds it
function checkProbs(p, where) {
  if (p.length !== 7) fail(`${where}: ${p.length} probabilities`);
  const s = p.reduce((a, b) => a + b, 0);
  if (Math.abs(s - 1) > 1e-4) fail(`${where}: probabilities sum to ${s}`);
  if (p.some((v) => !(v >= 0 && v <= 1))) fail(`${where}: probability out of [0,1]: ${p}`);
}
const argmax = (p) => p.reduce((b, v, i) => (v > p[b] ? i : b), 0);

if (mode === 'events') {
  const [sensor, count, prefix = 'lstm@', spanPeriods = '22'] = args;  // span: (N_in - 1) * stride
  const sp = BigInt(spanPeriods);
  if (msgs.length !== Number(count)) fail(`${msgs.length} events, expected ${count}`);
  let prev = null;
  msgs.forEach((m, i) => {
    const w = `event ${i}`;
    if (m.sensor !== sensor) fail(`${w}: sensor ${m.sensor}`);
    if (names[m.class_id] !== m.class_name) fail(`${w}: class ${m.class_id} named ${m.class_name}`);
    checkProbs(m.probabilities, w);
    if (argmax(m.probabilities) !== m.class_id) fail(`${w}: class ${m.class_id} is not the argmax of ${m.probabilities}`);
    if (!m.model_name.startsWith(prefix)) fail(`${w}: model_name ${m.model_name}`);
    const s = ns(m.window_start), e = ns(m.window_end);
    if (ns(m.header.stamp) !== e) fail(`${w}: header stamp is not window_end`);
    const span = e - s;
    if (span < sp * period - 1000000n || span > sp * period + 1000000n) fail(`${w}: window spans ${span} ns, not ${sp} periods`);
    if (m.header.frame_id !== 'fv_optical') fail(`${w}: frame_id ${m.header.frame_id}`);
    if (prev !== null && e <= prev) fail(`${w}: window_end not increasing`);
    prev = e;
  });
  console.log(`ok: ${msgs.length} events on ${sensor}, classes ${[...new Set(msgs.map((m) => m.class_name))].join(',')}`);
} else if (mode === 'predicted') {
  const [sensor, horizons, rows, cols] = args.map((a, i) => (i === 0 ? a : Number(a)));
  if (msgs.length === 0) fail('no predicted fields');
  msgs.forEach((m, i) => {
    const w = `prediction ${i}`;
    if (m.sensor !== sensor) fail(`${w}: sensor ${m.sensor}`);
    if (m.horizons !== horizons || m.stamps.length !== horizons) fail(`${w}: horizons ${m.horizons}, ${m.stamps.length} stamps`);
    if (m.rows !== rows || m.cols !== cols) fail(`${w}: grid ${m.rows}x${m.cols}`);
    const n = horizons * rows * cols;
    if (m.dx.length !== n || m.dy.length !== n) fail(`${w}: ${m.dx.length}/${m.dy.length} values, expected ${n}`);
    if (m.dx.some((v) => !Number.isFinite(v)) || m.dy.some((v) => !Number.isFinite(v))) fail(`${w}: non-finite value`);
    let t = ns(m.header.stamp);
    m.stamps.forEach((s, h) => {
      const d = ns(s) - t;
      if (d !== 2n * period) fail(`${w}: horizon ${h + 1} is ${d} ns after the previous frame, not 2 periods`);
      t = ns(s);
    });
    if (!m.model_name.startsWith('pixelmotionnet@')) fail(`${w}: model_name ${m.model_name}`);
  });
  console.log(`ok: ${msgs.length} predictions of ${horizons} fields on ${sensor}`);
} else if (mode === 'forecast') {
  const [sensor, horizonsS] = args;
  const horizons = Number(horizonsS);
  if (msgs.length === 0) fail('no forecasts');
  msgs.forEach((m, i) => {
    const w = `forecast ${i}`;
    if (m.sensor !== sensor) fail(`${w}: sensor ${m.sensor}`);
    if (m.horizons !== horizons || m.class_ids.length !== horizons || m.stamps.length !== horizons ||
        m.probabilities.length !== 7 * horizons) fail(`${w}: sizes ${m.horizons} ${m.class_ids.length} ${m.probabilities.length}`);
    for (let h = 0; h < horizons; ++h) {
      const p = m.probabilities.slice(7 * h, 7 * h + 7);
      checkProbs(p, `${w} horizon ${h + 1}`);
      if (argmax(p) !== m.class_ids[h]) fail(`${w} horizon ${h + 1}: class ${m.class_ids[h]} is not the argmax`);
    }
    if (!/^pixelmotionnet@[0-9a-f]{8}\+lstm@[0-9a-f]{8}$/.test(m.model_name)) fail(`${w}: model_name ${m.model_name}`);
  });
  console.log(`ok: ${msgs.length} forecasts of ${horizons} horizons on ${sensor}`);
} else if (mode === 'diag' || mode === 'diag-last') {
  const [proc, sensor, ...conds] = args;
  const mine = msgs.filter((m) => m.process === proc && m.sensor === sensor);
  if (mine.length === 0) fail(`no Diagnostics of ${proc}/${sensor}`);
  const ok = (m) => conds.every((c) => {
    if (c.startsWith('level=')) return m.level === Number(c.slice(6));
    if (c.startsWith('message~')) return m.message.includes(c.slice(8));
    const [, k, op, v] = c.match(/^([^=>]+)(>=|=)(.*)$/) || fail(`bad condition ${c}`);
    // NAME or NAME+NAME2+...: the sum of those counters (all must be present).
    const parts = k.split('+').map((n) => m.counters.find((x) => x.name === n));
    if (parts.some((x) => !x)) return false;
    const value = parts.reduce((a, x) => a + x.value, 0);
    return op === '>=' ? value >= Number(v) : value === Number(v);
  });
  const last = mine[mine.length - 1];
  const hit = mode === 'diag' ? mine.find(ok) : ok(last) ? last : undefined;
  if (!hit) {
    fail(`${mode === 'diag' ? 'no' : 'the last'} Diagnostics of ${proc}/${sensor} ${mode === 'diag' ? 'with' : 'has not'} ` +
         `${conds.join(' ')}; last: ${JSON.stringify(last)}`);
  }
  console.log(`ok: diagnostics ${proc}/${sensor}: level ${hit.level} '${hit.message}'`);
} else {
  fail(`unknown mode ${mode}`);
}
