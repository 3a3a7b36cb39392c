"""The player (thesis ch. 5): a streaming pipeline from FML to frames and sound, live or to a file.

    reader.reader_for(source)            script reader: a path, "-", FML text, a stream, a Document
    splitter.build_program(doc, ...)     timeline -> per-frame FaceState (visemes from the speech
                                         track) + the sound placed in time
    generators.make_generator(name, character, size)   video kernel ("fix", "morph", plug-ins)
    audio_kernel.TrackAudioKernel        sound in blocks of one frame (eq. 5.1)
    mixer.StreamMixer                    frames and blocks in step, made ahead on worker threads
    sinks.*                              live callback, MP4, WAV, PNG sequence, .fap, features JSONL
    export.render_to_file(...)           a story to a file, with progress and cancel
    player.Player                        load / play / pause / stop / seek / set_event
Interfaces: core.render.protocols.
"""
