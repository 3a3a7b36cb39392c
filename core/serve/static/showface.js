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
// Events (CustomEvent, data in .detail): "frame" {index, t_ms, bytes}, "audio" {index, t_ms,
// samples, level (RMS 0..1)}, "waiting" {event, at_ms}, "end" {shown, dropped}, "state" {state, position_ms},
// "error" {message}, "close". Every request returns a Promise that rejects with the server's
// message (FILE:LINE:COL: ... for bad FML). Frames are drawn on `canvas` and sound is played
// with WebAudio, both `lead` seconds behind arrival (a jitter buffer), so they stay together.
"use strict";

class ShowFacePlayer extends EventTarget {
  constructor(url, options = {}) {
    super();
    if (!url) {
      const scheme = location.protocol === "https:" ? "wss:" : "ws:";
      url = `${scheme}//${location.host}/ws`;
    }
    this.canvas = options.canvas || null;
    this.lead = options.lead ?? 0.08;
    this.sound = options.sound ?? true;
    this.info = null;
    this.hello = null;
    this.stats = { frames: 0, audioBlocks: 0, samples: 0, frameBytes: 0, audioBytes: 0,
                   textBytes: 0, outOfOrder: 0, firstFrameAt: null, lastFrameAt: null };
    this._lastIndex = { 1: -1, 2: -1 };
    this._pending = new Map();
    this._nextId = 1;
    this._audio = null;
    this._audioTime = 0;
    this.ws = new WebSocket(url);
    this.ws.binaryType = "arraybuffer";
    this.ready = new Promise((resolve, reject) => {
      this._readyResolve = resolve;
      this.ws.onerror = () => reject(new Error(`cannot connect to ${url}`));
    });
    this.ws.onmessage = (m) => this._message(m.data);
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
  pause() { return this._request("pause"); }
  stop() { return this._request("stop"); }
  seek(ms) { return this._request("seek", { ms }); }
  setEvent(name, value) { return this._request("event", { name, value }); }
  // change: {attribute, value} (value null removes it) or {text} for a <talk>
  edit(path, change) { return this._request("edit", { path, ...change }); }
  on(name, fn) { this.addEventListener(name, fn); return this; }
  once(name) { return new Promise((resolve) => this.addEventListener(name, (e) => resolve(e.detail), { once: true })); }
  close() { this.ws.close(); if (this._audio) this._audio.close(); }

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
    if (!this.canvas) return;
    createImageBitmap(new Blob([jpeg], { type: "image/jpeg" })).then((bitmap) => {
      setTimeout(() => {
        const c = this.canvas;
        if (c.width !== bitmap.width) { c.width = bitmap.width; c.height = bitmap.height; }
        c.getContext("2d").drawImage(bitmap, 0, 0);
        bitmap.close();
      }, this.lead * 1000);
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
    this._emit("audio", { index, t_ms, samples: pcm.length, level });
    if (!this.sound || !this.info || pcm.length === 0) return;
    const ctx = this._context();
    const audio = ctx.createBuffer(1, pcm.length, this.info.sample_rate);
    const out = audio.getChannelData(0);
    for (let i = 0; i < pcm.length; i++) out[i] = pcm[i] / 32768;
    const source = ctx.createBufferSource();
    source.buffer = audio;
    source.connect(ctx.destination);
    // blocks follow each other without gaps; after a pause, start again `lead` ahead
    this._audioTime = Math.max(this._audioTime, ctx.currentTime + this.lead);
    source.start(this._audioTime);
    this._audioTime += audio.duration;
  }

  // frames a second arriving at the page (over the frames received so far)
  get fps() {
    const s = this.stats;
    return s.frames > 1 ? (s.frames - 1) / ((s.lastFrameAt - s.firstFrameAt) / 1000) : 0;
  }

  get audioState() { return this._audio ? this._audio.state : "none"; }

  _context() {
    if (!this._audio) this._audio = new AudioContext({ sampleRate: this.info.sample_rate });
    return this._audio;
  }

  _resumeAudio() { if (this._audio && this._audio.state === "suspended") this._audio.resume(); }
}

window.ShowFacePlayer = ShowFacePlayer;
