# The workspace on a clean Debian 12, set up by the same script the README uses on a host.
# Build from the repository root (scripts/container_test.sh builds it and runs make test/demo):
#   podman build -f docker/Dockerfile -t iiwa-teleop .     # or: docker build ...
#   podman run --rm iiwa-teleop                           # the headless demo (make demo)
#   podman run --rm iiwa-teleop make test                 # lint, unit tests, rostests
# The base is Debian's bookworm image; with no image registry, make it from Debian's packages
# (debootstrap + podman import, docker/README.md "Offline base image") and pass --build-arg BASE=.
ARG BASE=debian:bookworm
FROM ${BASE}

ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
# make and ca-certificates are what the README's two commands assume on a host (pip uses https).
# apt-get clean: a debootstrapped base, unlike Debian's registry image, keeps the .deb files.
RUN apt-get update && apt-get install -y --no-install-recommends make ca-certificates \
    && apt-get clean && rm -rf /var/lib/apt/lists/*

WORKDIR /ws
# The Debian and PyPI packages first, in a layer of their own: a change to the code rebuilds
# only the last layer (catkin_make, seconds), not the ~1 GB of packages.
COPY scripts/setup.sh /ws/scripts/setup.sh
COPY requirements.txt constraints.txt /ws/
# A site whose https goes through an inspecting proxy, or that has its own PyPI mirror, passes
# them for the build only (not kept in the image): --build-arg PIP_CERT=/run/host-ca.crt
# -v /etc/ssl/certs/ca-certificates.crt:/run/host-ca.crt:ro, --build-arg PIP_INDEX_URL=...
ARG PIP_CERT
ARG PIP_INDEX_URL
RUN scripts/setup.sh --no-build && apt-get clean && rm -rf /var/lib/apt/lists/* /root/.cache/pip

# The workspace itself (.dockerignore leaves out the host's build/, devel/ and .venv/).
COPY . /ws
RUN scripts/setup.sh

# Every command runs in the README's environment (venv python first, devel/setup.bash).
ENTRYPOINT ["/ws/scripts/env.sh"]
CMD ["make", "demo"]
