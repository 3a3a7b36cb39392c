"""`showface serve`: a local HTTP server with a page and a JavaScript player (thesis §5.3.2's
ShowFacePlayer for today's browsers). The page sends an FML story as text; the server plays it
with its one character and streams JPEG frames and PCM sound blocks back over a WebSocket.

Modules: protocol (messages, limits, the binary frame format), session (one page's Player),
server (HTTP + WebSocket on one port), bandwidth (FML text against MP4 and the stream), static/
(player.html, page.js, showface.js).
"""
