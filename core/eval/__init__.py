"""The thesis's chapter 6 as measurements ShowFace runs on itself (`showface eval`).

measures (eq. 6.1, 6.2, validity rules) and transfer (the IMM FTF experiment) belong to the face
work; the rest is the evaluation: realism (IMM, every generator against the real photos),
flow_transfer (the optical-flow baseline carried to other people), lipsync (GRID: animated vs real
mouth, speech distance), mouth (landmarks in video frames), timeliness (fps, real-time factor,
machine), criteria (Table 6-1/6-3), report and plots (the report folder), progress (callbacks).
"""
