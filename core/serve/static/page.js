// The page's controls on a ShowFacePlayer (showface.js). window.sfPlayer is the player.
"use strict";

const STORY = `<fml>
  <model><event name="user" val="-1"/></model>
  <story>
    <act><par><talk>Hello! Shall I smile?</talk><hdmv type="yaw" val="10" duration="1200"/></par></act>
    <act><excl ev_name="user">
      <talk ev_val="0">Maybe later.</talk>
      <par ev_val="1"><talk>Here you are.</talk><expr type="smile" val="90" duration="1500"/></par>
    </excl></act>
  </story>
</fml>`;

const $ = (id) => document.getElementById(id);
const player = new ShowFacePlayer(undefined, { canvas: $("face") });
window.sfPlayer = player;

function status(text) { $("status").textContent = text; }
function showError(message) { $("error").textContent = message; }
function run(promise) { return promise.then((r) => { showError(""); return r; }, () => {}); }

$("fml").value = STORY;
player.ready.then((hello) => status(`connected: character ${hello.character}, ${hello.size} px`),
                  (e) => status(e.message));
player.on("error", (e) => showError(e.detail.message));
player.on("loaded", (e) => status(`loaded: ${(e.detail.duration_ms / 1000).toFixed(2)} s, ` +
                                  `${e.detail.fml_bytes} bytes of FML`));
player.on("state", (e) => status(`${e.detail.state} at ${(e.detail.position_ms / 1000).toFixed(2)} s`));
player.on("waiting", (e) => status(`waiting for event "${e.detail.event}"`));
player.on("end", (e) => status(`end: ${e.detail.shown} frames shown, ${e.detail.dropped} dropped`));
player.on("close", () => status("disconnected"));
setInterval(() => {
  const s = player.stats;
  $("stats").textContent = `received ${s.frames} frames (${(s.frameBytes / 1024).toFixed(0)} KiB), ` +
    `${s.audioBlocks} sound blocks (${(s.audioBytes / 1024).toFixed(0)} KiB), ` +
    `${player.fps.toFixed(1)} frames/s, sound ${player.audioState}; ` +
    `drawn ${s.drawn} on the ${player.clock} clock (${player.drawnFps.toFixed(1)} frames/s), ` +
    `${s.dropped} dropped, A/V offset mean ${s.offsetMean.toFixed(1)} ms, max ${s.offsetMax.toFixed(1)} ms`;
}, 500);

$("load").onclick = () => run(player.load($("fml").value));
$("play").onclick = () => run(player.play());
$("pause").onclick = () => run(player.pause());
$("stop").onclick = () => run(player.stop());
$("set-event").onclick = () => run(player.setEvent($("event-name").value, $("event-value").value));
