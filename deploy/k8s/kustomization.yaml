apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: hairsim
resources:
  - namespace.yaml
  - hairsim-service.yaml
  - hairsim-statefulset.yaml
  - router.yaml
  - gateway.yaml
  - network-policy.yaml
configMapGenerator:
  # Rendered from deploy/nginx/hairsim.conf.template by
  #   deploy/nginx/render.sh k8s /var/run/hairsim hairsim 3 > deploy/k8s/nginx.conf
  # (a test checks that the two agree).
  - name: hairsim-router
    files:
      - nginx.conf
generatorOptions:
  disableNameSuffixHash: false
