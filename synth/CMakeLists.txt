# synth: gain header and record emitter; LMI search later
