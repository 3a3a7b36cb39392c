// ShowFacePlayer: the thesis's web player (§5.3.2) over a WebSocket to `showface serve`.
//
//   const player = new ShowFacePlayer();            // or new ShowFacePlayer("ws://127.0.0.1:8765/ws", {canvas})
//   await player.ready;                              // connected; player.hello has the limits
//   const info = await player.load(fmlText);         // {duration_ms, fps, frames, pending, events, ...}
//   player.on("waiting", e => player.setEvent(e.detail.event, 1));
//   player.on("end", () => console.log("done"));
//   await player.play();                             // also pause(), stop(), seek(ms), edit(path, change),
//                                                    // append("<act>...</act>"), loadFrom(url)
//
// Events (CustomEvent, data in .detail): "frame" {index, t_ms, bytes} (a frame arrived), "audio"
// {index, t_ms, samples, level (RMS 0..1), start (AudioContext time it plays at, or null)},
// "present" {index, t_ms, clock, due_ms, offset_ms} (a frame was drawn), "waiting" {event, at_ms},
// "end" {shown, dropped}, "state" {state, position_ms}, "error" {message}, "close". Every request
// returns a Promise that rejects with the server's message (FILE:LINE:COL: ... for bad FML).
//
// Options: canvas, lead (s, default 0.08: the jitter buffer to start with, and the least it
// shrinks to), adaptive (default true: the lead follows the arrival jitter; false keeps it fixed),
// maxLead (s, default 0.3: the most it grows to), sound (default true), sync ("clock", the
// default, or "delay": the first version's fixed delay after arrival), queue (frames that may
// wait to be drawn, default 12).
//
// The adaptive lead (a jitter buffer): each sound block's transit (arrival less its place in
// the stream) is compared with the least transit of the last ~4 s; the lead wanted is 1.25 x
// the largest recent excess + 20 ms, between lead and maxLead. It jumps up at once and decays
// by 10 ms a second of steady stream. Sound already scheduled is never moved: the lead grows by
// a short silence put before a quiet block and shrinks by skipping the start of a quiet block;
// a block that came too late to follow the last one starts 30 ms after it arrived.
// Frames follow, because each block's story time stays mapped to where it plays. A block is
// late (a gap: sound missing) only when it arrives after the previous one has finished;
// stats.gaps and stats.gapMs count those, stats.padMs and stats.trimMs the silence put in or
// skipped on purpose, stats.lead (ms, now) and stats.leadMax the lead.
//
// Keeping pictures with the sound (sync "clock"): sound blocks are scheduled back to back on a
// WebAudio AudioContext `lead` ahead, so the block of story time t_ms starts at context time T;
// a frame of story time t is due when the sound being heard (getOutputTimestamp, or currentTime
// less outputLatency and baseLatency) reaches T + (t - t_ms). A requestAnimationFrame loop draws
// the latest due frame; older due ones are dropped, early ones wait. Without sound (sound: false,
// no AudioContext, or one the browser keeps suspended) frames are due on a steady wall clock:
// performance.now() of the first frame plus lead. A jump in the stream (seek, a new story, play
// again from the start) and stop() start a new mapping; after pause() the next block anchors
// anew. player.stats: drawn, dropped, offsets (ms, drawn - due, one per drawn frame), offsetMean,
// offsetMax (largest |offset|), early (drawn before due), clock ("audio" | "wall").
"use strict";

const MAX_OFFSETS = 20000;        // per-frame offsets kept in stats (13 minutes at 25 fps)
const SAFETY = 0.015;             // s: a block starting sooner than this after now is late
const QUIET = 0.004;              // RMS below which a block is silence (a pause put in is not heard)
const TRANSITS = 100;             // blocks whose transit is remembered (4 s at 25 fps)
const DECAY = 0.01;               // s of lead given back a second of steady stream

class ShowFacePlayer extends EventTarget {
  constructor(url, options = {}) {
    super();
    if (!url) {
      const scheme = location.protocol === "https:" ? "wss:" : "ws:";
      url = `${scheme}//${location.host}/ws`;
    }
    this.canvas = options.canvas || null;
    this.lead = options.lead ?? 0.08;
    this.maxLead = Math.max(options.maxLead ?? 0.3, this.lead);
    this._transits = [];           // recent block transits (s), see _adapt
    this._nominal = null;          // AudioContext time the stream's next block would arrive at
    this._resumeAfter = 0;         // after a pause: where the sound scheduled before it ends
    this.adaptive = options.adaptive ?? true;    // also sets _lead (the lead now, s) and _peak
    this.sound = options.sound ?? true;
    this.sync = options.sync ?? "clock";
    this.queueLimit = options.queue ?? 12;
    this.info = null;
    this.hello = null;
    this.stats = { frames: 0, audioBlocks: 0, samples: 0, frameBytes: 0, audioBytes: 0,
                   textBytes: 0, outOfOrder: 0, firstFrameAt: null, lastFrameAt: null };
    this.resetStats();
    this._lastIndex = { 1: -1, 2: -1 };
    this._pending = new Map();
    this._nextId = 1;
    this._audio = null;
    this._audioTime = 0;
    this._sources = new Set();     // scheduled sound, stopped on a jump in the stream
    this._blocks = new Map();      // block index -> {t_ms, start}: story time -> AudioContext time
    this._wallOrigin = null;       // {at (performance.now() ms), t_ms} without sound
    this._queue = [];              // decoded frames waiting for their time, in story order
    this._epoch = 0;               // decodes of a stream before a jump are thrown away
    this._drawnT = -Infinity;
    this._raf = null;
    this._jitter = null;
    this._held = [];               // [release time, message] held by simulateJitter
    this.ws = new WebSocket(url);
    this.ws.binaryType = "arraybuffer";
    this.ready = new Promise((resolve, reject) => {
      this._readyResolve = resolve;
      this.ws.onerror = () => reject(new Error(`cannot connect to ${url}`));
    });
    this.ws.onmessage = (m) => this._receive(m.data);
    this.ws.onclose = (e) => {
      for (const { reject } of this._pending.values()) reject(new Error("connection closed"));
      this._pending.clear();
      this._emit("close", { code: e.code, reason: e.reason });
    };
  }

  // ---- the API (thesis: CreateMedia, Play, Stop, SetEvent) --------------------------------
  load(fml, { events, keepPosition, name } = {}) {
    return this._request("load", { fml, events, keep_position: !!keepPosition, name })
      .then((info) => { this.info = info; this._emit("loaded", info); return info; });
  }
  // the thesis's Script Reader "from an Internet address": the browser fetches, the server
  // only ever gets the text
  loadFrom(url, options = {}) {
    return fetch(url).then((r) => {
      if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
      return r.text();
    }).then((text) => this.load(text, options));
  }
  // more <act>s at the end of the playing story: it goes on as it is written
  append(acts) { return this._request("append", { fml: acts }).then((info) => { this.info = info; return info; }); }
  createMedia(fml, options) { return this.load(fml, options); }   // the ActiveX control's name
  play() {
    if (this.sound && this.info) this._context();   // made in the user's click: allowed to sound
    this._resumeAudio();
    return this._request("play");
  }
  // what was sent before the pause plays out with its frames; the wall clock starts again
  pause() {
    return this._request("pause").then((r) => { this._wallOrigin = null; this._anchorAnew(); return r; });
  }
  stop() {
    this._resetSync();
    return this._request("stop").then((r) => { this._resetSync(); return r; });
  }
  seek(ms) { this._resetSync(); return this._request("seek", { ms }); }
  setEvent(name, value) { return this._request("event", { name, value }); }
  // change: {attribute, value} (value null removes it) or {text} for a <talk>
  edit(path, change) { return this._request("edit", { path, ...change }); }
  on(name, fn) { this.addEventListener(name, fn); return this; }
  once(name) { return new Promise((resolve) => this.addEventListener(name, (e) => resolve(e.detail), { once: true })); }
  close() { this.ws.close(); this._resetSync(); if (this._audio) this._audio.close(); }

  // frames a second arriving at the page (over the frames received so far)
  get fps() {
    const s = this.stats;
    return s.frames > 1 ? (s.frames - 1) / ((s.lastFrameAt - s.firstFrameAt) / 1000) : 0;
  }
  // frames a second drawn on the canvas
  get drawnFps() {
    const s = this.stats;
    return s.drawn > 1 ? (s.drawn - 1) / ((s.lastDrawnAt - s.firstDrawnAt) / 1000) : 0;
  }
  get audioState() { return this._audio ? this._audio.state : "none"; }
  get adaptive() { return this._adaptive; }
  // switching starts again from `lead`
  set adaptive(on) { this._adaptive = !!on; this._lead = this.lead; this._peak = 0; }
  // the sound's lead now (s): `lead` when fixed, else where the jitter moved it
  get currentLead() { return this._lead; }
  // the clock frames are due on now: "audio", "wall", or "delay" (fixed delay after arrival)
  get clock() { return this.sync === "delay" ? "delay" : (this._audioRunning() ? "audio" : "wall"); }

  // the presentation counters start again (received-bytes counters are kept)
  resetStats() {
    Object.assign(this.stats, { drawn: 0, dropped: 0, early: 0, offsets: [], offsetMean: 0,
                                offsetMax: 0, clock: null, firstDrawnAt: null, lastDrawnAt: null,
                                gaps: 0, gapMs: 0, padMs: 0, trimMs: 0,
                                lead: this._lead * 1000, leadMax: this._lead * 1000 });
    this._offsetSum = 0;
  }

  // A test aid: hold every incoming message 0..maxMs (seeded random), in order, as a jittery
  // network would; with stallMs, also stall now and then (every stallEvery ms, 0.5-1.5x) for
  // 0.5-1x stallMs, holding everything that arrives meanwhile, as a server or page that stalls
  // under load does. simulateJitter(0) turns it off.
  simulateJitter(maxMs, seed = 1, { stallMs = 0, stallEvery = 1000 } = {}) {
    this._jitter = maxMs > 0 || stallMs > 0
      ? { maxMs, stallMs, stallEvery, random: seededRandom(seed), nextStall: null, stallEnd: 0 }
      : null;
  }

  // ---- inside -------------------------------------------------------------------------------
  _emit(name, detail) { this.dispatchEvent(new CustomEvent(name, { detail })); }

  _request(type, body = {}) {
    const id = this._nextId++;
    const text = JSON.stringify({ id, type, ...body });
    return this.ready.then(() => new Promise((resolve, reject) => {
      this._pending.set(id, { resolve, reject });
      this.ws.send(text);
    }));
  }

  _receive(data) {
    const j = this._jitter;
    if (!j && !this._held.length) return this._message(data);
    // held in one queue: timers alone could fire out of order (they round to whole ms)
    const now = performance.now();
    let hold = j ? j.random() * j.maxMs : 0;
    if (j && j.stallMs > 0) {
      if (j.nextStall === null) j.nextStall = now + j.stallEvery * (0.5 + j.random());
      if (now >= j.nextStall) {
        j.stallEnd = now + j.stallMs * (0.5 + 0.5 * j.random());
        j.nextStall = j.stallEnd + j.stallEvery * (0.5 + j.random());
      }
      hold = Math.max(hold, j.stallEnd - now);
    }
    const release = Math.max(this._held.length ? this._held[this._held.length - 1][0] : 0,
                             now + hold);
    this._held.push([release, data]);
    if (this._held.length === 1) this._release();
  }

  _release() {
    const held = this._held;
    while (held.length && held[0][0] <= performance.now()) this._message(held.shift()[1]);
    if (held.length) setTimeout(() => this._release(), Math.max(0, held[0][0] - performance.now()));
  }

  _message(data) {
    if (typeof data === "string") {
      this.stats.textBytes += data.length;
      const msg = JSON.parse(data);
      if (msg.type === "reply") {
        const waiter = this._pending.get(msg.id);
        if (!waiter) { if (!msg.ok) this._emit("error", { message: msg.error }); return; }
        this._pending.delete(msg.id);
        if (msg.ok) waiter.resolve(msg.result);
        else { this._emit("error", { message: msg.error }); waiter.reject(new Error(msg.error)); }
      } else if (msg.type === "hello") {
        this.hello = msg;
        this._readyResolve(msg);
      } else {
        this._emit(msg.type, msg);
      }
      return;
    }
    const view = new DataView(data);
    const kind = view.getUint8(0), index = view.getUint32(4, true), t_ms = view.getFloat64(8, true);
    // sound is never dropped, so a block that does not follow the last one is a jump in the
    // stream (seek, a new story, play from the start): a new mapping
    if (kind === 2 && this._lastIndex[2] >= 0 && index !== this._lastIndex[2] + 1) this._resetSync();
    if (index <= this._lastIndex[kind]) this.stats.outOfOrder += 1;
    this._lastIndex[kind] = index;
    const payload = new Uint8Array(data, 16);
    if (kind === 1) this._frame(index, t_ms, payload);
    else if (kind === 2) this._block(index, t_ms, data.slice(16));
  }

  _frame(index, t_ms, jpeg) {
    const now = performance.now();
    this.stats.frames += 1;
    this.stats.frameBytes += jpeg.byteLength;
    if (this.stats.firstFrameAt === null) this.stats.firstFrameAt = now;
    this.stats.lastFrameAt = now;
    this._emit("frame", { index, t_ms, bytes: jpeg.byteLength });
    const frame = { index, t_ms, arrived: now, bitmap: null, clock: null, due: null };
    if (this.sync !== "delay" && !this._audioRunning()) this._dueOnWall(frame);   // from arrival
    const epoch = this._epoch;
    if (!this.canvas) { this._enqueue(frame); return; }
    createImageBitmap(new Blob([jpeg], { type: "image/jpeg" })).then((bitmap) => {
      if (epoch !== this._epoch) { bitmap.close(); return; }
      frame.bitmap = bitmap;
      this._enqueue(frame);
    }, () => {});
  }

  _block(index, t_ms, buffer) {
    const pcm = new Int16Array(buffer);
    this.stats.audioBlocks += 1;
    this.stats.samples += pcm.length;
    this.stats.audioBytes += buffer.byteLength;
    let energy = 0;
    for (let i = 0; i < pcm.length; i++) energy += pcm[i] * pcm[i];
    const level = pcm.length ? Math.sqrt(energy / pcm.length) / 32768 : 0;
    let plan = { start: null, gap: 0, pad: 0, trim: 0 };
    if (this.sound && this.info && pcm.length > 0) plan = this._schedule(pcm, level);
    const start = plan.start;
    if (start !== null) {
      this._blocks.set(index, { t_ms, start });
      if (this._blocks.size > 256) this._blocks.delete(this._blocks.keys().next().value);
    }
    // start: the AudioContext time the block's first sample maps to (a skipped start included)
    this._emit("audio", { index, t_ms, samples: pcm.length, level, start, gap: plan.gap,
                          pad: plan.pad, trim: plan.trim, lead: this._lead });
  }

  _schedule(pcm, level) {
    const ctx = this._context();
    const audio = ctx.createBuffer(1, pcm.length, this.info.sample_rate);
    const out = audio.getChannelData(0);
    for (let i = 0; i < pcm.length; i++) out[i] = pcm[i] / 32768;
    const source = ctx.createBufferSource();
    source.buffer = audio;
    source.connect(ctx.destination);
    const now = ctx.currentTime, dur = audio.duration, s = this.stats;
    const plan = { start: null, gap: 0, pad: 0, trim: 0 };
    const fresh = this._audioTime === 0;          // a new mapping or after a pause: anchor anew
    const excess = this.adaptive ? this._adapt(now, dur, fresh) : 0;
    let at;
    if (fresh) {
      at = Math.max(now + this._lead, this._resumeAfter);
      this._resumeAfter = 0;
    } else if (!this.adaptive) {
      // the fixed lead: blocks follow each other; one arriving less than `lead` ahead of its
      // slot goes `lead` ahead again (a gap)
      at = Math.max(this._audioTime, now + this._lead);
      plan.gap = at - this._audioTime;
    } else {
      // where this block would play had it arrived with the least recent transit
      const wanted = now - excess + this._lead;
      at = this._audioTime;
      if (at < now + SAFETY) {                     // too late to follow: sound is missing
        // just late enough to start cleanly (the gap is heard: keep it short); the lead then
        // grows in quiet blocks
        at = now + 2 * SAFETY;
        plan.gap = at - this._audioTime;
      } else if (level < QUIET && wanted - at > 0.005) {
        plan.pad = wanted - at;                    // grow: a silence before a quiet block
        at = wanted;
      } else if (level < QUIET && at - wanted > 0.005) {
        plan.trim = Math.min(at - wanted, dur / 2);   // shrink: skip the start of a quiet block
      }
    }
    if (plan.gap > 1e-6) { s.gaps += 1; s.gapMs += plan.gap * 1000; } else plan.gap = 0;
    s.padMs += plan.pad * 1000;
    s.trimMs += plan.trim * 1000;
    s.lead = this._lead * 1000;
    s.leadMax = Math.max(s.leadMax, s.lead);
    source.start(at, plan.trim);
    this._sources.add(source);
    source.onended = () => this._sources.delete(source);
    this._audioTime = at + dur - plan.trim;
    plan.start = at - plan.trim;
    return plan;
  }

  // This block's transit excess over the least recent one (s), and the lead it calls for. The
  // transit is measured on the AudioContext clock against the stream's own timeline (each
  // block one block's duration after the last), so it holds the jitter only.
  _adapt(now, dur, fresh) {
    if (fresh || this._nominal === null) { this._nominal = now; this._transits = []; }
    const transit = now - this._nominal;
    this._nominal += dur;
    const t = this._transits;
    t.push(transit);
    if (t.length > TRANSITS) t.shift();
    const excess = transit - Math.min(...t);
    this._peak = Math.max(excess, this._peak - DECAY * dur);
    this._lead = Math.min(this.maxLead, Math.max(this.lead, 1.25 * this._peak + 0.02));
    return excess;
  }

  // after a pause the stream stops and starts again: the next block anchors `lead` ahead
  // (no gap), with the lead learned so far
  _anchorAnew() { this._resumeAfter = this._audioTime; this._audioTime = 0; this._nominal = null; }

  // ---- presenting frames at their time -----------------------------------------------------
  _enqueue(frame) {
    if (this.sync === "delay") {            // the first version: drawn `lead` after arrival
      const epoch = this._epoch;
      setTimeout(() => {
        if (epoch === this._epoch) this._draw(frame, performance.now());
        else if (frame.bitmap) frame.bitmap.close();
      }, this.lead * 1000);
      return;
    }
    if (frame.t_ms <= this._drawnT) { this._drop(frame); return; }   // a later one is up
    const q = this._queue;
    let k = q.length;
    while (k > 0 && q[k - 1].t_ms > frame.t_ms) k--;
    q.splice(k, 0, frame);
    while (q.length > this.queueLimit) this._drop(q.shift());
    if (this._raf === null) this._raf = requestAnimationFrame(() => this._tick());
  }

  _tick() {
    this._raf = null;
    const now = performance.now(), q = this._queue;
    const heard = this._audioRunning() ? this._heardTime(now) : null;
    let latest = -1;
    for (let k = 0; k < q.length; k++) {
      const f = q[k];
      if (f.clock === null) this._assignDue(f, heard !== null, now);
      if (f.clock === null) continue;                 // its sound block is not here yet
      if (f.clock === "audio" && heard === null) this._dueOnWall(f);   // the sound stopped
      const at = f.clock === "audio" ? heard * 1000 : now;
      if (at >= f.due) latest = k;
    }
    if (latest >= 0) {                                // the latest due frame wins
      const due = q.splice(0, latest + 1), f = due.pop();
      for (const late of due) this._drop(late);
      this._draw(f, now, heard);
    }
    if (q.length) this._raf = requestAnimationFrame(() => this._tick());
  }

  _assignDue(f, audio, now) {
    const b = audio ? this._blocks.get(f.index) : undefined;
    if (b) {
      f.clock = "audio";
      f.due = (b.start + (f.t_ms - b.t_ms) / 1000) * 1000;
    } else if (!audio || now - f.arrived > this._lead * 1000 + 250) {
      this._dueOnWall(f);                              // no sound to follow
    }
  }

  _dueOnWall(f) {
    if (this._wallOrigin === null) this._wallOrigin = { at: f.arrived + this.lead * 1000, t_ms: f.t_ms };
    f.clock = "wall";
    f.due = this._wallOrigin.at + (f.t_ms - this._wallOrigin.t_ms);
  }

  _draw(f, now, heard) {
    const c = this.canvas;
    if (f.bitmap) {
      if (c.width !== f.bitmap.width) { c.width = f.bitmap.width; c.height = f.bitmap.height; }
      c.getContext("2d").drawImage(f.bitmap, 0, 0);
      f.bitmap.close();
    }
    this._drawnT = f.t_ms;
    if (this.sync === "delay") {             // measured against the clock it would be due on
      heard = this._audioRunning() ? this._heardTime(now) : null;
      this._assignDue(f, heard !== null, Infinity);
    }
    const at = f.clock === "audio" ? heard * 1000 : now;
    const offset = at - f.due;
    const s = this.stats;
    s.drawn += 1;
    if (s.firstDrawnAt === null) s.firstDrawnAt = now;
    s.lastDrawnAt = now;
    s.clock = f.clock;
    if (offset < 0) s.early += 1;
    if (s.offsets.length < MAX_OFFSETS) s.offsets.push(offset);
    this._offsetSum += offset;
    s.offsetMean = this._offsetSum / s.drawn;
    s.offsetMax = Math.max(s.offsetMax, Math.abs(offset));
    this._emit("present", { index: f.index, t_ms: f.t_ms, clock: f.clock, due_ms: f.due, offset_ms: offset });
  }

  _drop(f) {
    if (f.bitmap) f.bitmap.close();
    this.stats.dropped += 1;
  }

  // the AudioContext time of the sound being heard at performance.now() `now`
  _heardTime(now) {
    const ctx = this._audio;
    if (ctx.getOutputTimestamp) {
      const o = ctx.getOutputTimestamp();
      if (o.performanceTime > 0 && o.contextTime > 0)
        return Math.min(ctx.currentTime, o.contextTime + (now - o.performanceTime) / 1000);
    }
    return ctx.currentTime - (ctx.outputLatency || 0) - (ctx.baseLatency || 0);
  }

  _audioRunning() { return this.sound && this._audio !== null && this._audio.state === "running"; }

  // a new mapping: scheduled sound stops, waiting frames go, the next block anchors anew
  _resetSync() {
    for (const s of this._sources) { try { s.stop(); } catch (e) { /* not started */ } }
    this._sources.clear();
    this._blocks.clear();
    for (const f of this._queue) if (f.bitmap) f.bitmap.close();
    this._queue = [];
    this._audioTime = 0;
    this._nominal = null;
    this._resumeAfter = 0;
    this._wallOrigin = null;
    this._drawnT = -Infinity;
    this._epoch += 1;
    this._lastIndex = { 1: -1, 2: -1 };
  }

  _context() {
    if (!this._audio) this._audio = new AudioContext({ sampleRate: this.info.sample_rate });
    return this._audio;
  }

  _resumeAudio() { if (this._audio && this._audio.state === "suspended") this._audio.resume(); }
}

// a small seeded generator (mulberry32) for simulateJitter: the same holds in every run
function seededRandom(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6D2B79F5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

window.ShowFacePlayer = ShowFacePlayer;
